// pkm enable / hold / estop / reset / fault: operator commands to the supervisor
// (and the gateway), confirmed by the SupervisorState that reflects them (dds_commander.hpp).

#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_commander.hpp"
#include "dds_message_json.hpp"
#include "pkm/model/config_loader.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

namespace {

// What every operator command's help says after its own line.
constexpr const char* kOperatorProse =
    "\nThe command is an OperatorCommand on pkm/operator_command (reliable), read by the\n"
    "supervisor and the gateway. pkm waits until a supervisor is there, sends the command\n"
    "(re-sending it with the same sequence number every 0.5 s), and prints the mode of the\n"
    "first SupervisorState that reflects it. Exit 1 with one line if no supervisor answers\n"
    "or the state does not follow within the timeout.\n";

void declareOperator(CLI::App& c, const std::string& what) {
  cmdline::setProse(c, what + kOperatorProse);
  cmdline::value(c, "timeout", "S", "seconds to wait for the supervisor and for its answer")
      ->default_str("5");
  declareJson(c, "the resulting SupervisorState as JSON");
}

}  // namespace

void declareEnable(CLI::App& c) {
  declareOperator(
      c,
      "Enables the drives (the gateway) and makes the supervisor operational: confirmed when\n"
      "its mode is READY (idle), RUNNING (on a trajectory) or DEGRADED (a drive marked\n"
      "faulted). From HOLD it resumes; a latched ESTOP / FAULT needs pkm reset first.\n");
  declareStackConfig(c, "for the joint names");
  declareDdsOptions(c);
}

void declareHold(CLI::App& c) {
  declareOperator(c, "Holds the current position: confirmed when the supervisor's mode is HOLD.\n");
  declareStackConfig(c, "for the joint names");
  declareDdsOptions(c);
}

void declareEstop(CLI::App& c) {
  declareOperator(c,
                  "Emergency stop (latched until pkm reset): confirmed when the mode is ESTOP.\n");
  declareStackConfig(c, "for the joint names");
  declareDdsOptions(c);
}

void declareReset(CLI::App& c) {
  declareOperator(
      c, "Resets a latched ESTOP / FAULT: confirmed when the mode is neither ESTOP nor FAULT.\n");
  declareStackConfig(c, "for the joint names");
  declareDdsOptions(c);
}

void declareFault(CLI::App& c) {
  declareOperator(
      c,
      "Marks the drive of JOINT (theta1, theta2, ... as in the config; or the ambient index)\n"
      "faulted: the supervisor drops it from the active actuation and goes to DEGRADED mode;\n"
      "confirmed when JOINT is no longer in active_joints. With --clear the drive is cleared\n"
      "again, confirmed when JOINT is back in active_joints.\n");
  cmdline::value(c, "joint", "JOINT", "the drive's joint")->required();
  cmdline::flag(c, "clear", "clear the drive's fault mark instead");
  declareStackConfig(c, "naming the joints");
  declareDdsOptions(c);
}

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

int operatorCommand(const Args& args, msg::OperatorAction action, bool joint_option) {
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

int runEnable(const Args& a) {
  return operatorCommand(a, msg::OPERATOR_ENABLE, false);
}
int runHold(const Args& a) {
  return operatorCommand(a, msg::OPERATOR_HOLD, false);
}
int runEstop(const Args& a) {
  return operatorCommand(a, msg::OPERATOR_ESTOP, false);
}
int runReset(const Args& a) {
  return operatorCommand(a, msg::OPERATOR_RESET, false);
}
int runFault(const Args& a) {
  return operatorCommand(a, msg::OPERATOR_MARK_FAULTED, true);
}

}  // namespace pkm::cli
