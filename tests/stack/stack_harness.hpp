#pragma once
// Starts the real service processes of the stack on a DDS domain of its own and talks to
// them over real DDS (no mocked middleware): operator commands, trajectories, and readers of
// what the stack publishes. Waiting is on DDS data with timeouts, never on sleeps.

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/participant.hpp"
#include "pkm/dds/shm_cleanup.hpp"
#include "pkm/process/process.hpp"
#include "test_domain.hpp"

namespace pkm::test {

using namespace std::chrono_literals;

inline const std::map<std::string, std::string>& serviceBinaries() {
  static const std::map<std::string, std::string> b = {{"gateway", PKM_SIM_GATEWAY},
                                                       {"estimator", PKM_ESTIMATOR},
                                                       {"controller", PKM_CONTROLLER},
                                                       {"supervisor", PKM_SUPERVISOR}};
  return b;
}

class Stack {
 public:
  static int& instances() {
    static int n = 0;
    return n;
  }

  /// ros2_names: every service with --ros2-names, and the harness's own participant too.
  /// security_dir: DDS Security from that make-pki.sh directory, every service with its own
  /// identity (--security DIR --identity NAME) and the harness as 'operator'.
  /// cyclic_readers: false for no harness readers of joint_state, ee_state and drive_command
  /// (joint_state, ee_state and drive_command stay null): the loop with no subscriber but the
  /// stack's own, as pkm launch runs it (bench_stack's loop runs).
  explicit Stack(std::string config = PKM_RIG_CONFIG, bool lockstep = true, bool ros2_names = false,
                 std::string security_dir = "", bool cyclic_readers = true)
      : config_(std::move(config)),
        lockstep_(lockstep),
        ros2_names_(ros2_names),
        security_dir_(std::move(security_dir)),
        domain_(testDomain()),
        dir_("/tmp/pkm-stack-" + std::to_string(getpid()) + "-" + std::to_string(++instances())) {
    std::filesystem::create_directories(dir_);
    dds::ParticipantOptions o;
    o.profiles_file = PKM_PROFILES;
    o.domain = domain_;
    o.name = "pkm-stack-test";
    o.ros2_names = ros2_names_;
    o.security_dir = security_dir_;
    o.identity = "operator";
    participant_ = std::make_unique<dds::Participant>(o);
    const auto cyc = [&](const char* t) {
      return std::string(t) + (lockstep_ ? "_lockstep_reader" : "_reader");
    };
    op = std::make_unique<dds::Writer<msg::OperatorCommand>>(
        *participant_, dds::kOperatorCommandTopic, "operator_command_writer");
    trajectory = std::make_unique<dds::Writer<msg::Trajectory>>(
        *participant_, dds::kTrajectoryTopic, "trajectory_writer");
    supervisor = std::make_unique<dds::Reader<msg::SupervisorState>>(
        *participant_, dds::kSupervisorStateTopic, "supervisor_state_reader");
    controller = std::make_unique<dds::Reader<msg::ControllerStatus>>(
        *participant_, dds::kControllerStatusTopic, "controller_status_reader");
    drive_status = std::make_unique<dds::Reader<msg::DriveStatus>>(
        *participant_, dds::kDriveStatusTopic, "drive_status_reader");
    if (!cyclic_readers) return;
    joint_state = std::make_unique<dds::Reader<msg::JointState>>(
        *participant_, dds::kJointStateTopic, cyc("joint_state"));
    ee_state = std::make_unique<dds::Reader<msg::EndEffectorState>>(
        *participant_, dds::kEeStateTopic, cyc("ee_state"));
    drive_command = std::make_unique<dds::Reader<msg::DriveCommand>>(
        *participant_, dds::kDriveCommandTopic, cyc("drive_command"));
  }

  ~Stack() {
    for (auto& [name, p] : procs_) p->signal(SIGTERM);
    for (auto& [name, p] : procs_) {
      if (!p->wait(5s)) p->kill9();
    }
    // Endpoints before their participant (members would go in the opposite order).
    op.reset();
    trajectory.reset();
    supervisor.reset();
    controller.reset();
    drive_status.reset();
    joint_state.reset();
    ee_state.reset();
    drive_command.reset();
    participant_.reset();
  }

  int domain() const { return domain_; }
  dds::Participant& participant() { return *participant_; }

  void start(const std::string& name, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {serviceBinaries().at(name), "--config",   config_,
                                     "--dds-profiles",           PKM_PROFILES, "--domain",
                                     std::to_string(domain_)};
    if (lockstep_) args.emplace_back("--lockstep");
    if (ros2_names_) args.emplace_back("--ros2-names");
    if (!security_dir_.empty()) {
      args.insert(args.end(), {"--security", security_dir_, "--identity", name});
    }
    args.insert(args.end(), common_args_.begin(), common_args_.end());
    args.insert(args.end(), extra.begin(), extra.end());
    process::Options o;
    o.argv = std::move(args);
    o.output = process::Options::Output::kFile;  // appended: a restarted service's too
    o.log_file = dir_ + "/" + name + ".log";
    o.parent_death_signal = SIGKILL;  // a test that dies takes its stack with it
    procs_[name] = std::make_unique<process::Process>(std::move(o));
  }

  /// Arguments every service started from now on gets (e.g. --rt-priority N).
  void setCommonArgs(std::vector<std::string> args) { common_args_ = std::move(args); }

  void startAll() {
    for (const char* n : {"supervisor", "estimator", "controller", "gateway"}) start(n);
  }

  /// The process id of a started service.
  pid_t pid(const std::string& name) const { return procs_.at(name)->pid(); }

  /// kill -9 (or another signal) one service and reap it.
  void kill9(const std::string& name) {
    process::Process& p = *procs_.at(name);
    p.kill9();
    // A killed participant leaves its shared-memory segments and port locks behind; a later
    // participant that reuses the port can stall on them. Remove the dead ones.
    dds::cleanAfterKill({p.pid()});
  }

  /// Exit status of a stopped service (SIGTERM then wait): the exit status, 128 + the signal
  /// that ended it, or -1 if it did not stop within 10 s (then killed).
  int stop(const std::string& name) {
    process::Process& p = *procs_.at(name);
    p.signal(SIGTERM);
    const auto status = p.wait(10s);
    if (!status) {
      p.kill9();
      return -1;
    }
    return process::exitCode(*status);
  }

  std::string logs() const {
    std::ostringstream all;
    for (const auto& [name, p] : procs_) {
      std::ifstream in(dir_ + "/" + name + ".log");
      all << "----- " << name << " -----\n" << in.rdbuf() << "\n";
    }
    return all.str();
  }

  void operatorCommand(msg::OperatorAction action, int joint = -1) {
    msg::OperatorCommand c;
    c.sequence_number(++op_sequence_);
    c.action(action);
    c.joint(joint);
    // Operator commands are volatile: wait (bounded) until the readers of the running
    // supervisor and gateway are matched, or the one that matched late would miss it.
    int want = 0;
    for (const char* n : {"supervisor", "gateway"}) {
      const auto it = procs_.find(n);
      want += it != procs_.end() && !it->second->status() ? 1 : 0;  // started, not stopped
    }
    op->waitForReaders(want, 10s);
    op->write(c);
  }

  /// Waits until a sample of `reader` satisfies pred (checked on every new sample).
  template <class T>
  bool waitFor(dds::Reader<T>& reader, const std::function<bool(const T&)>& pred,
               std::chrono::milliseconds timeout, T* out = nullptr) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    T s;
    while (std::chrono::steady_clock::now() < until) {
      reader.wait(50ms);
      while (reader.take(s)) {
        if (pred(s)) {
          if (out != nullptr) *out = s;
          return true;
        }
      }
    }
    return false;
  }

  bool waitMode(msg::Mode mode, std::chrono::milliseconds timeout,
                msg::SupervisorState* out = nullptr) {
    return waitFor<msg::SupervisorState>(
        *supervisor, [&](const msg::SupervisorState& s) { return s.mode() == mode; }, timeout, out);
  }

  std::unique_ptr<dds::Writer<msg::OperatorCommand>> op;
  std::unique_ptr<dds::Writer<msg::Trajectory>> trajectory;
  std::unique_ptr<dds::Reader<msg::SupervisorState>> supervisor;
  std::unique_ptr<dds::Reader<msg::ControllerStatus>> controller;
  std::unique_ptr<dds::Reader<msg::DriveStatus>> drive_status;
  std::unique_ptr<dds::Reader<msg::JointState>> joint_state;
  std::unique_ptr<dds::Reader<msg::EndEffectorState>> ee_state;
  std::unique_ptr<dds::Reader<msg::DriveCommand>> drive_command;

 private:
  std::string config_;
  bool lockstep_;
  bool ros2_names_;
  std::string security_dir_;
  std::vector<std::string> common_args_;
  int domain_;
  std::string dir_;
  std::unique_ptr<dds::Participant> participant_;
  std::map<std::string, std::unique_ptr<process::Process>> procs_;
  std::uint64_t op_sequence_ = 0;
};

/// Runs the circle through the stack and returns the controller's RMS error over the motion.
double runCircle(Stack& stack, std::uint32_t id, double frequency, double duration);

/// A circle request like the demo's.
inline msg::Trajectory circle(std::uint32_t id, double cx, double cy, double r, double f,
                              double duration) {
  msg::Trajectory t;
  t.id(id);
  t.kind(msg::TRAJECTORY_CIRCLE);
  t.center_x(cx);
  t.center_y(cy);
  t.radius(r);
  t.frequency(f);
  t.duration(duration);
  return t;
}

}  // namespace pkm::test
