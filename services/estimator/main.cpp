// pkm-estimator: parse arguments and config, build the node, run, shut down cleanly.

#include <spdlog/spdlog.h>

#include "estimator_node.hpp"
#include "pkm/model/config_loader.hpp"
#include "service_main.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "forward kinematics via G~, velocities, encoder residual and sigma_min: joint_state\n"
    "in, ee_state out",
    "",
    {}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService(
      "pkm-estimator", kHelp, argc, argv, [](const pkm::svc::ServiceArgs& a) {
        const auto mechanism = pkm::model::loadMechanism(a.config);
        pkm::svc::EstimatorNode node(mechanism, a.config, a);
        spdlog::info("pkm-estimator: running ({})", a.lockstep ? "lock-step" : "real-time");
        pkm::svc::enterCycle();  // above its own participant's threads
        const int rc = node.run(pkm::svc::stopFlag());
        spdlog::info("pkm-estimator: stopped");
        return rc;
      });
}
