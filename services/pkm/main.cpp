// pkm: the command line of the pkm control stack. One subcommand per file (cmd_*.cpp).

#include <iostream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "pkm/model/config_loader.hpp"

namespace pkm::cli {

int runIk(const std::vector<std::string>& argv);
int runFk(const std::vector<std::string>& argv);
int runAtlas(const std::vector<std::string>& argv);
int runDynamics(const std::vector<std::string>& argv);
int runSimulate(const std::vector<std::string>& argv);
int runTrack(const std::vector<std::string>& argv);
extern const char* const kIkHelp;
extern const char* const kFkHelp;
extern const char* const kAtlasHelp;
extern const char* const kDynamicsHelp;
extern const char* const kSimulateHelp;
extern const char* const kTrackHelp;

// The stack's commands over DDS (cmd_topics, cmd_status, cmd_operator, cmd_trajectory,
// cmd_launch).
int runTopics(const std::vector<std::string>& argv);
int runEcho(const std::vector<std::string>& argv);
int runStatus(const std::vector<std::string>& argv);
int runEnable(const std::vector<std::string>& argv);
int runHold(const std::vector<std::string>& argv);
int runEstop(const std::vector<std::string>& argv);
int runReset(const std::vector<std::string>& argv);
int runFault(const std::vector<std::string>& argv);
int runMove(const std::vector<std::string>& argv);
int runCircle(const std::vector<std::string>& argv);
int runLaunch(const std::vector<std::string>& argv);
int runRecord(const std::vector<std::string>& argv);
int runReplay(const std::vector<std::string>& argv);
int runPlot(const std::vector<std::string>& argv);
extern const char* const kTopicsHelp;
extern const char* const kEchoHelp;
extern const char* const kStatusHelp;
extern const char* const kEnableHelp;
extern const char* const kHoldHelp;
extern const char* const kEstopHelp;
extern const char* const kResetHelp;
extern const char* const kFaultHelp;
extern const char* const kMoveHelp;
extern const char* const kCircleHelp;
extern const char* const kLaunchHelp;
extern const char* const kRecordHelp;
extern const char* const kReplayHelp;
extern const char* const kPlotHelp;

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"ik", "inverse kinematics, G^T, G~ and conditioning at a point", kIkHelp, runIk},
      {"fk", "forward kinematics from actuator angles (all solutions)", kFkHelp, runFk},
      {"atlas", "singularity atlas: singular curves, pleats, umbrellas, plots", kAtlasHelp,
       runAtlas},
      {"dynamics", "constrained dynamics at a state: X_dd, Theta_dd, lambda, M, P_w", kDynamicsHelp,
       runDynamics},
      {"simulate", "open-loop forward dynamics for given actuator torques (CSV)", kSimulateHelp,
       runSimulate},
      {"track", "closed-loop tracking against the simulator (Fig. 11: --compare)", kTrackHelp,
       runTrack},
      {"launch", "start the stack's processes (sim), optionally run the demo", kLaunchHelp,
       runLaunch},
      {"status", "live view of the running stack: mode, rates, errors, latency", kStatusHelp,
       runStatus},
      {"topics", "the pkm topics, types and QoS profiles; --live: what is on the domain",
       kTopicsHelp, runTopics},
      {"echo", "print the decoded samples of a pkm topic", kEchoHelp, runEcho},
      {"record", "record the pkm topics into an MCAP file (Foxglove, rosbag2)", kRecordHelp,
       runRecord},
      {"replay", "republish a pkm record file with its recorded timing", kReplayHelp, runReplay},
      {"plot", "PNGs of a pkm record file: tracking error, sigma_min, torques, latency", kPlotHelp,
       runPlot},
      {"enable", "operator: enable the drives (supervisor operational: READY)", kEnableHelp,
       runEnable},
      {"hold", "operator: hold position (supervisor -> HOLD)", kHoldHelp, runHold},
      {"estop", "operator: emergency stop (supervisor -> ESTOP)", kEstopHelp, runEstop},
      {"reset", "operator: reset after ESTOP / FAULT", kResetHelp, runReset},
      {"fault", "operator: mark a drive faulted (degraded mode) or clear it", kFaultHelp, runFault},
      {"move", "send a point-to-point trajectory and wait for the supervisor's verdict", kMoveHelp,
       runMove},
      {"circle", "send a circle trajectory and wait for the supervisor's verdict", kCircleHelp,
       runCircle},
  };
  return list;
}

}  // namespace pkm::cli

namespace {

void printUsage(std::ostream& out) {
  out << "usage: pkm COMMAND [OPTIONS]   (pkm COMMAND --help for a command's options)\n\n"
         "commands:\n";
  for (const auto& c : pkm::cli::commands()) {
    out << "  " << c.name << std::string(12 - std::string(c.name).size(), ' ') << c.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    printUsage(std::cout);
    return args.empty() ? 2 : 0;
  }
  const std::string name = args[0];
  args.erase(args.begin());
  for (const auto& c : pkm::cli::commands()) {
    if (name != c.name) continue;
    for (const auto& a : args) {
      if (a == "--help" || a == "-h") {
        std::cout << c.help;
        return 0;
      }
    }
    try {
      return c.run(args);
    } catch (const pkm::cli::UsageError& e) {
      std::cerr << "pkm " << name << ": " << e.what() << " (see pkm " << name << " --help)\n";
      return 2;
    } catch (const pkm::model::ConfigError& e) {
      std::cerr << "pkm " << name << ": config error: " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "pkm " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "pkm: unknown command '" << name << "' (see pkm --help)\n";
  return 2;
}
