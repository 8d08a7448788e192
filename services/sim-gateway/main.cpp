// pkm-sim-gateway: parse arguments and config, build the gateway over the plant backend, run,
// shut down cleanly.

#include <spdlog/spdlog.h>

#include "gateway_node.hpp"
#include "pkm/model/config_loader.hpp"
#include "plant_backend.hpp"
#include "service_main.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "the plant simulator behind the gateway's topics: drive_command, operator_command\n"
    "and supervisor_state in; joint_state and drive_status out",
    "", ""};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService(
      "pkm-sim-gateway", kHelp, argc, argv, {}, [](const pkm::svc::ServiceArgs& a) {
        const auto mechanism = pkm::model::loadMechanism(a.config);
        const auto cfg = pkm::svc::loadGatewayConfig(a.config);
        pkm::svc::GatewayNode node({"pkm-sim-gateway", "sim-gateway"}, mechanism, cfg, a,
                                   pkm::svc::makePlantBackend(mechanism, cfg));
        spdlog::info("pkm-sim-gateway: {} mode, period {} ms, watchdog {} cycles",
                     a.lockstep ? "lock-step" : "real-time", cfg.period * 1e3, cfg.watchdog_cycles);
        const int rc = node.run(pkm::svc::stopFlag(), a.cycles);
        spdlog::info("pkm-sim-gateway: stopped");
        return rc;
      });
}
