// pkm enable / hold / estop / reset / fault: operator commands to the supervisor
// (and the gateway), confirmed by the SupervisorState that reflects them (dds_commander.hpp).

#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_commander.hpp"
#include "dds_message_json.hpp"
#include "pkm/model/config_loader.hpp"

namespace pkm::cli {

#define PKM_OPERATOR_USAGE(cmd) \
  "usage: pkm " cmd " [--timeout S] [--domain N] [--dds-profiles FILE] [--json]\n\n"

#define PKM_OPERATOR_OPTIONS                                                                   \
  "\nThe command is an OperatorCommand on pkm/operator_command (reliable), read by the\n"      \
  "supervisor and the gateway. pkm waits until a supervisor is there, sends the command\n"     \
  "(re-sending it with the same sequence number every 0.5 s), and prints the mode of the\n"    \
  "first SupervisorState that reflects it. Exit 1 with one line if no supervisor answers\n"    \
  "or the state does not follow within the timeout.\n"                                         \
  "  --timeout S     seconds to wait for the supervisor and for its answer (default 5)\n"      \
  "  --domain N      DDS domain id (default $PKM_DDS_DOMAIN, else 0)\n"                        \
  "  --dds-profiles  Fast DDS XML profiles (default $PKM_DDS_PROFILES, else the source\n"      \
  "                  tree's deploy/dds/pkm-profiles.xml)\n"                                    \
  "  --discovery-server IP:PORT[;IP:PORT]  Fast DDS Discovery Server(s) instead of\n"          \
  "                  multicast (default $PKM_DISCOVERY_SERVER, else $ROS_DISCOVERY_SERVER)\n"  \
  "  --security DIR  DDS Security (deploy/security/make-pki.sh; default $PKM_SECURITY) as\n"   \
  "                  --identity NAME (default $PKM_IDENTITY, else operator)\n"                 \
  "  --ros2-names    ROS 2 topic and type names, as the stack's (default $PKM_ROS2_NAMES=1)\n" \
  "  --json          the resulting SupervisorState as JSON\n"

extern const char* const kEnableHelp = PKM_OPERATOR_USAGE("enable")
    "Enables the drives (the gateway) and makes the supervisor operational: confirmed when\n"
    "its mode is READY (idle), RUNNING (on a trajectory) or DEGRADED (a drive marked\n"
    "faulted). From HOLD it resumes; a latched ESTOP / FAULT needs pkm reset first.\n"
    PKM_OPERATOR_OPTIONS;
extern const char* const kHoldHelp = PKM_OPERATOR_USAGE("hold")
    "Holds the current position: confirmed when the supervisor's mode is HOLD.\n"
    PKM_OPERATOR_OPTIONS;
extern const char* const kEstopHelp = PKM_OPERATOR_USAGE("estop")
    "Emergency stop (latched until pkm reset): confirmed when the mode is ESTOP.\n"
    PKM_OPERATOR_OPTIONS;
extern const char* const kResetHelp = PKM_OPERATOR_USAGE("reset")
    "Resets a latched ESTOP / FAULT: confirmed when the mode is neither ESTOP nor FAULT.\n"
    PKM_OPERATOR_OPTIONS;
extern const char* const kFaultHelp =
    "usage: pkm fault --joint JOINT [--clear] [--config FILE] [--timeout S] [--domain N]\n"
    "                 [--dds-profiles FILE] [--json]\n\n"
    "Marks the drive of JOINT (theta1, theta2, ... as in the config; or the ambient index)\n"
    "faulted: the supervisor drops it from the active actuation and goes to DEGRADED mode;\n"
    "confirmed when JOINT is no longer in active_joints. With --clear the drive is cleared\n"
    "again, confirmed when JOINT is back in active_joints.\n"
    "  --config FILE   mechanism YAML naming the joints (default $PKM_CONFIG, else the\n"
    "                  source tree's deploy/config/hkust-rig.yaml)\n" PKM_OPERATOR_OPTIONS;

#undef PKM_OPERATOR_USAGE
#undef PKM_OPERATOR_OPTIONS

namespace {

/// Joint names for printing (the default config's chain count when it loads).
std::string jointList(const std::vector<int>& joints, int num_chains) {
  std::string out;
  for (int j : joints) {
    out += (out.empty() ? "" : ",") +
           (num_chains > 0 ? model::jointName(j, num_chains) : std::to_string(j));
  }
  return out.empty() ? "none" : out;
}

int operatorCommand(const std::vector<std::string>& argv, msg::OperatorAction action,
                    bool joint_option) {
  const Args args(argv,
                  ddsFlags(joint_option ? std::set<std::string>{"json", "clear"}
                                        : std::set<std::string>{"json"}),
                  ddsValueOptions(joint_option ? std::set<std::string>{"timeout", "joint", "config"}
                                               : std::set<std::string>{"timeout"}));
  const auto timeout = secondsOption(args, "timeout", 5.0);
  int joint = -1;
  int num_chains = 0;
  if (joint_option) {
    const std::string name = args.get("joint");
    try {
      num_chains = model::loadMechanism(configFile(args)).numChains();
    } catch (const model::ConfigError&) {
      if (args.has("config")) throw;
    }
    std::optional<int> j;
    if (num_chains > 0) j = model::parseJointName(name, num_chains);
    if (!j && !name.empty() && name.find_first_not_of("0123456789") == std::string::npos) {
      j = std::stoi(name);
    }
    if (!j) throw UsageError("unknown joint '" + name + "'");
    joint = *j;
    if (args.has("clear")) action = msg::OPERATOR_CLEAR_FAULTED;
  } else {
    try {
      num_chains = model::loadMechanism(configFile(args)).numChains();
    } catch (const std::exception&) {
      num_chains = 0;  // the names are only for printing
    }
  }
  dds::Participant participant(participantOptions(args, "pkm-operator"));
  Commander commander(participant, timeout);
  const OperatorResult r = commander.operate(action, joint);
  if (args.has("json")) {
    Json out = toJson(r.state);
    out["action"] = operatorActionName(action);
    if (joint >= 0) out["joint"] = joint;
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::string reason = r.state.reason().to_string();
  std::printf("mode %s%s  (active joints %s)\n", modeName(r.state.mode()),
              reason.empty() ? "" : (": " + reason).c_str(),
              jointList(r.state.active_joints(), num_chains).c_str());
  return 0;
}

}  // namespace

int runEnable(const std::vector<std::string>& a) {
  return operatorCommand(a, msg::OPERATOR_ENABLE, false);
}
int runHold(const std::vector<std::string>& a) {
  return operatorCommand(a, msg::OPERATOR_HOLD, false);
}
int runEstop(const std::vector<std::string>& a) {
  return operatorCommand(a, msg::OPERATOR_ESTOP, false);
}
int runReset(const std::vector<std::string>& a) {
  return operatorCommand(a, msg::OPERATOR_RESET, false);
}
int runFault(const std::vector<std::string>& a) {
  return operatorCommand(a, msg::OPERATOR_MARK_FAULTED, true);
}

}  // namespace pkm::cli
