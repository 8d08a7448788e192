// pkm-supervisor: parse arguments and config, build the node, run, shut down cleanly.

#include <spdlog/spdlog.h>

#include "pkm/model/config_loader.hpp"
#include "service_main.hpp"
#include "supervisor_node.hpp"

namespace {
const pkm::svc::ServiceHelp kHelp{
    "singularity supervisor, modes and trajectory checks: supervisor_state and\n"
    "singularity out",
    "",
    {}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService("pkm-supervisor", kHelp, argc, argv,
                              [](const pkm::svc::ServiceArgs& a) {
                                const auto mechanism = pkm::model::loadMechanism(a.config);
                                pkm::svc::SupervisorNode node(mechanism, a.config, a);
                                spdlog::info("pkm-supervisor: running");
                                pkm::svc::enterCycle();  // above its own participant's threads
                                const int rc = node.run(pkm::svc::stopFlag());
                                spdlog::info("pkm-supervisor: stopped");
                                return rc;
                              });
}
