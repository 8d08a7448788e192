#pragma once
// pkm-estimator: joint_state -> ee_state. Forward kinematics via G~ from the last estimate
// (paper §4.1), velocities, passive angles, the encoder-consistency residual and sigma_min
// of the actuation Jacobian G^T. Malformed or stale joint_states are rejected and counted.
// The logic is EstimatorCore's (libs/stack/estimator_core.hpp); the node reads the
// samples, calls the core and writes the estimate.
//
// Threading: the event-driven cycle. One thread, the one in run(), owns all of the node's
// state (core, samples, event-log producer) and runs every cycle; there is no node mutex. The
// joint_state reader's data callback, on a Fast DDS thread, only posts a dds::Wakeup (an
// atomic increment and a futex wake: no lock, no cycle, no allocation). run() reads the
// wake-up's epoch, takes and handles every pending joint_state (one cycle each), then sleeps
// on the futex until the epoch moves. The callback may hold the reader's lock and takes nothing
// else; run() takes the reader's lock (inside take) while holding nothing: no lock order
// exists between them, so the stall of the first data-callback design (start() draining a
// reader under the node mutex a data callback was waiting for) cannot happen.

#include <atomic>
#include <memory>

#include "pkm/model/mechanism.hpp"
#include "service_main.hpp"

namespace pkm::svc {

class EstimatorNode {
 public:
  EstimatorNode(const model::Mechanism& m, const std::string& config_path, const ServiceArgs& args);
  ~EstimatorNode();
  int run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkm::svc
