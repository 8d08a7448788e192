// pkm: the command line of the pkm control stack. One subcommand per file (cmd_*.cpp).

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "pkm/cmdline/cmdline.hpp"
#include "pkm/model/config_loader.hpp"

namespace pkm::cli {

void declareIk(CLI::App& c);
int runIk(const Args& args);
void declareFk(CLI::App& c);
int runFk(const Args& args);
void declareAtlas(CLI::App& c);
int runAtlas(const Args& args);
void declareDynamics(CLI::App& c);
int runDynamics(const Args& args);
void declareSimulate(CLI::App& c);
int runSimulate(const Args& args);
void declareTrack(CLI::App& c);
int runTrack(const Args& args);

// The stack's commands over DDS (cmd_topics, cmd_status, cmd_operator, cmd_trajectory,
// cmd_launch).
void declareTopics(CLI::App& c);
int runTopics(const Args& args);
void declareEcho(CLI::App& c);
int runEcho(const Args& args);
void declareStatus(CLI::App& c);
int runStatus(const Args& args);
void declareEnable(CLI::App& c);
int runEnable(const Args& args);
void declareHold(CLI::App& c);
int runHold(const Args& args);
void declareEstop(CLI::App& c);
int runEstop(const Args& args);
void declareReset(CLI::App& c);
int runReset(const Args& args);
void declareFault(CLI::App& c);
int runFault(const Args& args);
void declareMove(CLI::App& c);
int runMove(const Args& args);
void declareCircle(CLI::App& c);
int runCircle(const Args& args);
void declareLaunch(CLI::App& c);
int runLaunch(const Args& args);
void declareRecord(CLI::App& c);
int runRecord(const Args& args);
void declareReplay(CLI::App& c);
int runReplay(const Args& args);
void declarePlot(CLI::App& c);
int runPlot(const Args& args);

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"ik", "inverse kinematics, G^T, G~ and conditioning at a point", declareIk, runIk},
      {"fk", "forward kinematics from actuator angles (all solutions)", declareFk, runFk},
      {"atlas", "singularity atlas: singular curves, pleats, umbrellas, plots", declareAtlas,
       runAtlas},
      {"dynamics", "constrained dynamics at a state: X_dd, Theta_dd, lambda, M, P_w",
       declareDynamics, runDynamics},
      {"simulate", "open-loop forward dynamics for given actuator torques (CSV)", declareSimulate,
       runSimulate},
      {"track", "closed-loop tracking against the simulator (Fig. 11: --compare)", declareTrack,
       runTrack},
      {"launch", "start the stack's processes (sim), optionally run the demo", declareLaunch,
       runLaunch},
      {"status", "live view of the running stack: mode, rates, errors, latency", declareStatus,
       runStatus},
      {"topics", "the pkm topics, types and QoS profiles; --live: what is on the domain",
       declareTopics, runTopics},
      {"echo", "print the decoded samples of a pkm topic", declareEcho, runEcho},
      {"record", "record the pkm topics into an MCAP file (Foxglove, rosbag2)", declareRecord,
       runRecord},
      {"replay", "republish a pkm record file with its recorded timing", declareReplay, runReplay},
      {"plot", "PNGs of a pkm record file: tracking error, sigma_min, torques, latency",
       declarePlot, runPlot},
      {"enable", "operator: enable the drives (supervisor operational: READY)", declareEnable,
       runEnable},
      {"hold", "operator: hold position (supervisor -> HOLD)", declareHold, runHold},
      {"estop", "operator: emergency stop (supervisor -> ESTOP)", declareEstop, runEstop},
      {"reset", "operator: reset after ESTOP / FAULT", declareReset, runReset},
      {"fault", "operator: mark a drive faulted (degraded mode) or clear it", declareFault,
       runFault},
      {"move", "send a point-to-point trajectory and wait for the supervisor's verdict",
       declareMove, runMove},
      {"circle", "send a circle trajectory and wait for the supervisor's verdict", declareCircle,
       runCircle},
  };
  return list;
}

}  // namespace pkm::cli

int main(int argc, char** argv) {
  namespace cmdline = pkm::cmdline;
  const std::vector<std::string> args(argv + 1, argv + argc);
  // One CLI11 parser: every command a subcommand, its options and help declared in its file.
  CLI::App app;
  cmdline::setUp(app, "pkm", "", "",
                 "COMMAND [OPTIONS]   (pkm COMMAND --help for a command's options)");
  app.require_subcommand(0, 1);  // a later word that names a command is just a word
  const pkm::cli::Command* command = nullptr;
  CLI::App* sub = nullptr;
  for (const auto& c : pkm::cli::commands()) {
    CLI::App* s = cmdline::subcommand(app, c.name, c.summary);
    c.declare(*s);
    if (!args.empty() && args[0] == c.name) {
      command = &c;
      sub = s;
    }
  }
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << cmdline::help(app);
    return args.empty() ? 2 : 0;
  }
  if (command == nullptr) {
    std::cerr << "pkm: unknown command '" << args[0] << "' (see pkm --help)\n";
    return 2;
  }
  const std::string name = command->name;
  if (cmdline::helpWanted(args)) {  // --help anywhere wins
    std::cout << cmdline::help(*sub);
    return 0;
  }
  try {
    cmdline::parse(app, args);
    return command->run(pkm::cli::Args(*sub, args));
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
