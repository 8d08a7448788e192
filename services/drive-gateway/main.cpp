// pkm-drive-gateway: parse arguments and config, build the gateway over the CiA 402 backend,
// run, shut down cleanly.
//   pkm-drive-gateway --config FILE [--transport socketcan:can0|unix:PATH] [common arguments]

#include <spdlog/spdlog.h>

#include "drive_backend.hpp"
#include "gateway_node.hpp"
#include "pkm/canopen/can_config.hpp"
#include "pkm/model/config_loader.hpp"
#include "service_main.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "the gateway's topics over CiA 402 drives (one per actuated joint) on a CANopen bus\n"
    "(SocketCAN or the unix stand-in)",
    "",
    {{"transport", "SPEC", "socketcan:IFACE or unix:PATH (default: can.transport of the config)"}}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService(
      "pkm-drive-gateway", kHelp, argc, argv, [](const pkm::svc::ServiceArgs& a) {
        const auto mechanism = pkm::model::loadMechanism(a.config);
        const auto cfg = pkm::svc::loadGatewayConfig(a.config);
        const auto can = pkm::canopen::loadCanConfig(a.config, mechanism);
        const std::string spec =
            a.extra.contains("transport") ? a.extra.at("transport") : can.transport;
        pkm::svc::GatewayNode node(
            {"pkm-drive-gateway", "drive-gateway"}, mechanism, cfg, a,
            pkm::svc::makeDriveBackend(mechanism, cfg, can, spec, a.lockstep));
        spdlog::info("pkm-drive-gateway: {} mode, period {} ms, watchdog {} cycles, transport {}",
                     a.lockstep ? "lock-step" : "real-time", cfg.period * 1e3, cfg.watchdog_cycles,
                     spec);
        pkm::svc::enterCycle();  // above its own participant's threads
        const int rc = node.run(pkm::svc::stopFlag(), a.cycles);
        spdlog::info("pkm-drive-gateway: stopped");
        return rc;
      });
}
