#pragma once
// pkm-drive-emulator and pkm-drive-gateway as real processes on the unix stand-in, and the test
// as the controller on real DDS (lock-step): it reads joint_state and answers every cycle with
// a drive_command, like pkm-controller does. The stack harness (tests/stack) starts the other
// services; the drive gateway takes the sim gateway's place there (PKM_SIM_GATEWAY).

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "control_socket.hpp"
#include "pkm/process/process.hpp"
#include "proc_children.hpp"
#include "stack_harness.hpp"

namespace pkm::test {

/// A child process with its output in a log file (pkm::process); SIGTERM and reaped on
/// destruction.
class Child {
 public:
  Child(std::vector<std::string> args, std::string log)
      : log_(std::move(log)), process_(options(std::move(args), log_)) {}
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  /// SIGTERM and wait (SIGKILL after 30 s); the exit status or 128 + the signal.
  int stop() { return process::exitCode(process_.stop(SIGTERM, std::chrono::seconds(30))); }
  std::string log() const {
    std::ifstream in(log_);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

 private:
  static process::Options options(std::vector<std::string> args, const std::string& log) {
    process::Options o;
    o.argv = std::move(args);
    o.output = process::Options::Output::kFile;
    o.log_file = log;
    return o;
  }
  std::string log_;
  process::Process process_;
};

class Emulator {
 public:
  explicit Emulator(const std::string& dir, const std::string& config = PKM_RIG_CAN_CONFIG)
      : bus_("unix:" + dir + "/can.sock"),
        control_(dir + "/emulator.ctl"),
        child_({PKM_DRIVE_EMULATOR, "--config", config, "--transport", bus_, "--control", control_},
               dir + "/emulator.log") {
    // Ready when it answers on its control socket (start-up only).
    for (int i = 0; i < 200; ++i) {
      try {
        command("status");
        return;
      } catch (const std::exception&) {
        usleep(20000);  // waiting for a process to come up, not synchronising with it
      }
    }
  }
  std::string command(const std::string& c) {
    return emu::sendControlCommand(control_, c, 2'000'000'000);
  }
  const std::string& bus() const { return bus_; }
  std::string log() const { return child_.log(); }
  /// SIGTERM, and wait: the bus goes away.
  int stop() { return child_.stop(); }

 private:
  std::string bus_, control_;
  Child child_;
};

/// The test as the controller: one drive_command per joint_state.
class CommandLoop {
 public:
  explicit CommandLoop(Stack& s)
      : stack_(s),
        writer_(s.participant(), dds::kDriveCommandTopic, "drive_command_lockstep_writer") {}

  /// Answers joint_states (torque tau, or nothing when `answer` is false) until pred holds or
  /// the timeout passes; the last joint_state in *out.
  bool until(const std::function<bool(const msg::JointState&)>& pred,
             std::chrono::milliseconds timeout, bool answer = true,
             std::vector<double> tau = {0.0, 0.0, 0.0}) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    msg::JointState js;
    while (std::chrono::steady_clock::now() < end) {
      stack_.joint_state->wait(std::chrono::milliseconds(50));
      while (stack_.joint_state->take(js)) {
        last = js;
        if (answer) {
          msg::DriveCommand c;
          c.stamp(js.stamp());
          c.joint(js.joint());
          c.torque(tau);
          writer_.write(c);
        }
        if (pred(js)) return true;
      }
    }
    return false;
  }
  msg::JointState last;

 private:
  Stack& stack_;
  dds::Writer<msg::DriveCommand> writer_;
};

/// The pid of this process's child running `binary` (-1 if none).
inline pid_t childRunning(const std::string& binary) {
  for (const auto& [pid, state] : childrenOf(getpid())) {
    std::ifstream cmd("/proc/" + std::to_string(pid) + "/cmdline");
    std::string argv0;
    std::getline(cmd, argv0, '\0');
    if (argv0 == binary) return pid;
  }
  return -1;
}

inline bool allStates(const msg::JointState& js, msg::DriveState s) {
  if (js.drive_state().size() != 3) return false;
  for (auto d : js.drive_state()) {
    if (d != s) return false;
  }
  return true;
}

}  // namespace pkm::test
