// pkm-controller: parse arguments and config, build the node, run, shut down cleanly.

#include <spdlog/spdlog.h>

#include "controller_node.hpp"
#include "pkm/model/config_loader.hpp"
#include "service_main.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "computed-torque (default), kinematic or joint PD control: ee_state, trajectory and\n"
    "supervisor_state in; drive_command and controller_status out",
    "",
    {{"controller", "KIND", "computed-torque (default), kinematic or pd"}}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService(
      "pkm-controller", kHelp, argc, argv, [](const pkm::svc::ServiceArgs& a) {
        const auto mechanism = pkm::model::loadMechanism(a.config);
        const auto it = a.extra.find("controller");
        const std::string kind = it == a.extra.end() ? "computed-torque" : it->second;
        pkm::svc::ControllerNode node(mechanism, a.config, kind, a);
        spdlog::info("pkm-controller: {} control ({})", kind,
                     a.lockstep ? "lock-step" : "real-time");
        pkm::svc::enterCycle();  // above its own participant's threads
        const int rc = node.run(pkm::svc::stopFlag());
        spdlog::info("pkm-controller: stopped");
        return rc;
      });
}
