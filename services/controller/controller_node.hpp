#pragma once
// pkm-controller: ee_state + trajectory -> drive_command. Computed torque (default, paper
// eq. 15-16), the kinematic controller (§4.1) or joint PD (Fig. 9), preload and saturation
// handling by null-space redistribution (libs/control). It obeys the supervisor: it runs only
// the trajectory the supervisor accepted; HOLD decelerates to and holds the current point;
// ESTOP (and FAULT, INIT) commands zero torque. In DEGRADED mode it distributes over the
// remaining drives. The logic is ControllerCore's (libs/stack/controller_core.hpp,
// ctl::ControlStep); the node reads the samples, calls the core and writes the command.
//
// Threading: the event-driven cycle. One thread, the one in run(), owns all of the node's
// state (core, samples, event-log producer) and runs every cycle; there is no node mutex. The
// data callbacks of the ee_state, supervisor_state and trajectory readers, on Fast DDS
// threads, only post one dds::Wakeup (an atomic increment and a futex wake: no lock, no
// cycle, no allocation). run() reads the wake-up's epoch, takes everything pending (the
// supervisor's states and trajectories, then one cycle per ee_state), then sleeps on the
// futex until the epoch moves. A callback may hold its reader's lock and takes nothing else;
// run() takes a reader's lock (inside take) while holding nothing: no lock order exists
// between them, so the stall of the first data-callback design (start() draining a reader
// under the node mutex a data callback was waiting for) cannot happen.

#include <atomic>
#include <memory>
#include <string>

#include "pkm/model/mechanism.hpp"
#include "service_main.hpp"

namespace pkm::svc {

class ControllerNode {
 public:
  /// controller: "computed-torque" (default), "kinematic" or "pd" (ctl::parseControllerKind).
  ControllerNode(const model::Mechanism& m, const std::string& config_path,
                 const std::string& controller, const ServiceArgs& args);
  ~ControllerNode();
  int run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkm::svc
