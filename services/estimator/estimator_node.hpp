#pragma once
// pkm-estimator: joint_state -> ee_state. Forward kinematics via G~ from the last estimate
// (paper §4.1), velocities, passive angles, the encoder-consistency residual and sigma_min
// of the actuation Jacobian G^T. Malformed or stale joint_states are rejected and counted.
// The logic is EstimatorCore's (services/common/estimator_core.hpp); the node reads the
// samples, calls the core and writes the estimate.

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
