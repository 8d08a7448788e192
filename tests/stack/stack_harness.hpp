#pragma once
// Starts the real service processes of the stack on a DDS domain of its own and talks to
// them over real DDS (no mocked middleware): operator commands, trajectories, and readers of
// what the stack publishes. Waiting is on DDS data with timeouts, never on sleeps.

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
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
  explicit Stack(std::string config = PKM_RIG_CONFIG, bool lockstep = true, bool ros2_names = false,
                 std::string security_dir = "")
      : config_(std::move(config)),
        lockstep_(lockstep),
        ros2_names_(ros2_names),
        security_dir_(std::move(security_dir)),
        domain_(static_cast<int>(20 + getpid() % 150)),
        dir_("/tmp/pkm-stack-" + std::to_string(getpid()) + "-" + std::to_string(++instances())) {
    std::system(("mkdir -p " + dir_).c_str());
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
    joint_state = std::make_unique<dds::Reader<msg::JointState>>(
        *participant_, dds::kJointStateTopic, cyc("joint_state"));
    ee_state = std::make_unique<dds::Reader<msg::EndEffectorState>>(
        *participant_, dds::kEeStateTopic, cyc("ee_state"));
    drive_command = std::make_unique<dds::Reader<msg::DriveCommand>>(
        *participant_, dds::kDriveCommandTopic, cyc("drive_command"));
  }

  ~Stack() {
    for (auto& [name, pid] : pids_) {
      if (pid > 0) kill(pid, SIGTERM);
    }
    for (auto& [name, pid] : pids_) {
      if (pid > 0) reap(name, 5000);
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
    const std::string log = dir_ + "/" + name + ".log";
    // Everything the child needs is prepared before fork(): the parent has DDS threads, so the
    // child may only make async-signal-safe calls (dup2, execv, _exit) until it execs.
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // a test that dies takes its stack with it
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
    if (fd >= 0) close(fd);
    pids_[name] = pid;
  }

  /// Arguments every service started from now on gets (e.g. --rt-priority N).
  void setCommonArgs(std::vector<std::string> args) { common_args_ = std::move(args); }

  void startAll() {
    for (const char* n : {"supervisor", "estimator", "controller", "gateway"}) start(n);
  }

  /// kill -9 (or another signal) one service and reap it.
  void kill9(const std::string& name) {
    const pid_t pid = pids_.at(name);
    kill(pid, SIGKILL);
    reap(name, 5000);
    // A killed participant leaves its shared-memory segments and port locks behind; a later
    // participant that reuses the port can stall on them. Remove the dead ones.
    std::system("fastdds shm clean > /dev/null 2>&1");
    dds::removeDataSharingSegments({pid});
  }

  /// Exit status of a stopped service (SIGTERM then wait).
  int stop(const std::string& name) {
    kill(pids_.at(name), SIGTERM);
    return reap(name, 10000);
  }

  std::string logs() const {
    std::ostringstream all;
    for (const auto& [name, pid] : pids_) {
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
      const auto it = pids_.find(n);
      want += it != pids_.end() && it->second > 0 ? 1 : 0;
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
  int reap(const std::string& name, int timeout_ms) {
    const pid_t pid = pids_.at(name);
    int status = 0;
    for (int waited = 0; waited < timeout_ms; waited += 10) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        pids_[name] = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(10000);  // reaping a child, not synchronising with it
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    pids_[name] = -1;
    return -1;
  }

  std::string config_;
  bool lockstep_;
  bool ros2_names_;
  std::string security_dir_;
  std::vector<std::string> common_args_;
  int domain_;
  std::string dir_;
  std::unique_ptr<dds::Participant> participant_;
  std::map<std::string, pid_t> pids_;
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
