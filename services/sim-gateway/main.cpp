// pkm-sim-gateway: parse arguments and config, build the gateway over the plant backend, run,
// shut down cleanly.

#include <spdlog/spdlog.h>

#include <iostream>
#include <stdexcept>

#include "gateway_node.hpp"
#include "pkm/model/config_loader.hpp"
#include "pkm/sim/plant_interface.hpp"
#include "plant_backend.hpp"
#include "service_main.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "the plant simulator behind the gateway's topics: drive_command, operator_command\n"
    "and supervisor_state in; joint_state and drive_status out",
    "",
    {{"plant", "model|mujoco",
      "the plant: the project's model of the mechanism (default) or MuJoCo built from the same "
      "config"}}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService(
      "pkm-sim-gateway", kHelp, argc, argv, [](const pkm::svc::ServiceArgs& a) {
        pkm::sim::PlantKind kind = pkm::sim::PlantKind::kModel;
        if (const auto it = a.extra.find("plant"); it != a.extra.end()) {
          try {
            kind = pkm::sim::parsePlantKind(it->second);
          } catch (const std::invalid_argument& e) {
            std::cerr << "pkm-sim-gateway: --plant: " << e.what() << " (see pkm-sim-gateway --help)"
                      << std::endl;
            return 2;
          }
        }
        const auto mechanism = pkm::model::loadMechanism(a.config);
        const auto cfg = pkm::svc::loadGatewayConfig(a.config);
        pkm::svc::GatewayNode node({"pkm-sim-gateway", "sim-gateway"}, mechanism, cfg, a,
                                   pkm::svc::makePlantBackend(mechanism, cfg, kind));
        spdlog::info("pkm-sim-gateway: {} mode, {} plant, period {} ms, watchdog {} cycles",
                     a.lockstep ? "lock-step" : "real-time", pkm::sim::toString(kind),
                     cfg.period * 1e3, cfg.watchdog_cycles);
        pkm::svc::enterCycle();  // above its own participant's threads
        const int rc = node.run(pkm::svc::stopFlag(), a.cycles);
        spdlog::info("pkm-sim-gateway: stopped");
        return rc;
      });
}
