#pragma once
// pkm-supervisor, the singularity supervisor (DESIGN.md, "Safety chain"): watches sigma_min
// of the active actuation Jacobian (warn / hold thresholds), the workspace, the estimator's
// encoder-consistency residual, the drives' faults and every participant's liveliness;
// publishes supervisor_state (mode + reason) and singularity status; checks each new
// trajectory against the active actuation's singular set before the controller may run it.
// With a drive faulted it switches to the remaining actuators (DEGRADED) and their singular
// curves (paper Example 2: two actuators leave singular curves in the workspace).
// The rules are SupervisorCore's (libs/stack/supervisor_core.hpp); the node reads the
// samples, calls the core, logs its notes and publishes its state.

#include <atomic>
#include <memory>
#include <string>

#include "pkm/model/mechanism.hpp"
#include "service_main.hpp"
#include "supervisor_core.hpp"  // SupervisorConfig

namespace pkm::svc {

/// The `supervisor:` section (optional).
SupervisorConfig loadSupervisorConfig(const std::string& path);

class SupervisorNode {
 public:
  SupervisorNode(const model::Mechanism& m, const std::string& config_path,
                 const ServiceArgs& args);
  ~SupervisorNode();
  int run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkm::svc
