#pragma once
// Tiny stand-ins for the stack's services over real DDS (libs/dds), for the tests of the
// command line: a supervisor that answers operator commands and trajectories, a controller
// that "runs" accepted trajectories with a known, constant tracking error, and the cyclic
// writers of the gateway and estimator. They speak the protocol of services/README.md as
// the CLI documents it (services/stack_client/dds_commander.hpp); they are not the real services.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "pkm/dds/endpoint.hpp"

namespace pkm::test {

using namespace std::chrono_literals;

struct FakeSupervisorOptions {
  double max_radius = 0.1;       ///< circles above are rejected
  bool reject_all = false;       ///< reject every trajectory
  bool ignore_commands = false;  ///< never changes mode (the CLI must time out)
  bool drop_first_send = false;  ///< acts only on the second copy of a command
  std::vector<int> joints = {0, 1, 2};
};

class FakeSupervisor {
 public:
  FakeSupervisor(dds::Participant& p, FakeSupervisorOptions o = {})
      : o_(std::move(o)),
        state_writer_(p, dds::kSupervisorStateTopic, "supervisor_state_writer"),
        singularity_writer_(p, dds::kSingularityTopic, "singularity_writer"),
        op_reader_(p, dds::kOperatorCommandTopic, "operator_command_reader"),
        traj_reader_(p, dds::kTrajectoryTopic, "trajectory_reader") {
    state_.mode(msg::MODE_READY);
    state_.active_joints(o_.joints);
    publish();
  }

  /// One iteration: waits up to 10 ms for a command, handles what came, heartbeat at 10 Hz.
  void step() {
    op_reader_.wait(10ms);
    bool changed = false;
    msg::OperatorCommand cmd;
    while (op_reader_.take(cmd)) changed |= handle(cmd);
    msg::Trajectory t;
    while (traj_reader_.take(t)) changed |= check(t);
    const auto now = std::chrono::steady_clock::now();
    if (changed || now - last_publish_ >= 100ms) publish();
    if (now - last_singularity_ >= 10ms) {
      msg::SingularityStatus s;
      s.sigma_min(2.5);
      s.sigma_warn(1.0);
      s.sigma_hold(0.5);
      singularity_writer_.write(s);
      last_singularity_ = now;
    }
  }

  void run(const std::atomic<bool>& stop) {
    while (!stop) step();
  }

  std::vector<msg::OperatorCommand> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  std::vector<msg::Trajectory> trajectories() const {
    std::lock_guard lock(mutex_);
    return trajectories_;
  }

 private:
  bool handle(const msg::OperatorCommand& c) {
    {
      std::lock_guard lock(mutex_);
      commands_.push_back(c);
    }
    if (o_.ignore_commands) return false;
    if (c.sequence_number() == last_sequence_) return false;  // a repeat
    if (o_.drop_first_send && c.sequence_number() != dropped_sequence_) {
      dropped_sequence_ = c.sequence_number();  // pretend the first copy was lost
      return false;
    }
    last_sequence_ = c.sequence_number();
    // The modes as the real supervisor (services/supervisor) uses them: READY is operational
    // and idle, RUNNING on a trajectory, DEGRADED with a drive marked faulted.
    auto& active = state_.active_joints();
    const bool stopped = state_.mode() == msg::MODE_ESTOP || state_.mode() == msg::MODE_FAULT;
    const msg::Mode normal =
        active.size() < o_.joints.size() ? msg::MODE_DEGRADED : msg::MODE_READY;
    switch (c.action()) {
      case msg::OPERATOR_ENABLE:
        if (!stopped) setMode(normal, "operator enable");  // a latched stop needs a reset
        break;
      case msg::OPERATOR_DISABLE:
        break;
      case msg::OPERATOR_HOLD:
        if (!stopped) setMode(msg::MODE_HOLD, "operator hold");
        break;
      case msg::OPERATOR_ESTOP:
        setMode(msg::MODE_ESTOP, "operator estop");
        break;
      case msg::OPERATOR_RESET:
        setMode(normal, "operator reset");
        break;
      case msg::OPERATOR_MARK_FAULTED:
        active.erase(std::remove(active.begin(), active.end(), c.joint()), active.end());
        if (!stopped)
          setMode(msg::MODE_DEGRADED, "drive " + std::to_string(c.joint()) + " faulted");
        break;
      case msg::OPERATOR_CLEAR_FAULTED:
        if (std::find(active.begin(), active.end(), c.joint()) == active.end()) {
          active.push_back(c.joint());
          std::sort(active.begin(), active.end());
        }
        if (active.size() == o_.joints.size() && state_.mode() == msg::MODE_DEGRADED) {
          setMode(msg::MODE_READY, "all drives available");
        }
        break;
    }
    return true;
  }

  bool check(const msg::Trajectory& t) {
    {
      std::lock_guard lock(mutex_);
      trajectories_.push_back(t);
    }
    const msg::Mode m = state_.mode();
    if (m == msg::MODE_HOLD || m == msg::MODE_ESTOP || m == msg::MODE_FAULT) {
      state_.rejected_trajectory(t.id());
      state_.reason("mode is not operational");
    } else if (o_.reject_all ||
               (t.kind() == msg::TRAJECTORY_CIRCLE && t.radius() > o_.max_radius)) {
      state_.rejected_trajectory(t.id());
      state_.reason(o_.reject_all ? "fake: rejected" : "circle leaves the workspace");
    } else {
      state_.accepted_trajectory(t.id());
      setMode(state_.mode() == msg::MODE_DEGRADED ? msg::MODE_DEGRADED : msg::MODE_RUNNING,
              "trajectory accepted");
    }
    return true;
  }

  void setMode(msg::Mode m, const std::string& reason) {
    state_.mode(m);
    state_.reason(reason);
  }

  void publish() {
    state_.sequence_number(state_.sequence_number() + 1);
    state_writer_.write(state_);
    last_publish_ = std::chrono::steady_clock::now();
  }

  FakeSupervisorOptions o_;
  dds::Writer<msg::SupervisorState> state_writer_;
  dds::Writer<msg::SingularityStatus> singularity_writer_;
  dds::Reader<msg::OperatorCommand> op_reader_;
  dds::Reader<msg::Trajectory> traj_reader_;
  msg::SupervisorState state_;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t dropped_sequence_ = 0;
  std::chrono::steady_clock::time_point last_publish_{}, last_singularity_{};
  mutable std::mutex mutex_;
  std::vector<msg::OperatorCommand> commands_;
  std::vector<msg::Trajectory> trajectories_;
};

/// Constant tracking error of the fake controller: |e| = 5 mm exactly.
inline constexpr double kFakeErrorX = 0.003;
inline constexpr double kFakeErrorY = 0.004;
/// Gateway clock advance per fake controller step (simulated, not wall time).
inline constexpr std::int64_t kFakeStepNs = 10'000'000;

/// Runs the trajectory the supervisor accepted (it needs the Trajectory sample for its
/// duration) and publishes ControllerStatus with a simulated 10 ms clock per step.
class FakeController {
 public:
  FakeController(dds::Participant& p, bool lockstep = false)
      : status_writer_(p, dds::kControllerStatusTopic, "controller_status_writer"),
        command_writer_(p, dds::kDriveCommandTopic,
                        lockstep ? "drive_command_lockstep_writer" : "drive_command_writer"),
        traj_reader_(p, dds::kTrajectoryTopic, "trajectory_reader"),
        state_reader_(p, dds::kSupervisorStateTopic, "supervisor_state_reader") {}

  void step() {
    msg::Trajectory t;
    while (traj_reader_.take(t)) known_.push_back(t);
    msg::SupervisorState s;
    while (state_reader_.take(s)) {
      if (s.accepted_trajectory() != 0 && s.accepted_trajectory() != running_) {
        for (const auto& k : known_) {
          if (k.id() == s.accepted_trajectory()) {
            running_ = k.id();
            end_ns_ = time_ns_ + static_cast<std::int64_t>(k.duration() * 1e9);
          }
        }
      }
      mode_ = s.mode();
    }
    time_ns_ += kFakeStepNs;
    ++cycles_;
    msg::ControllerStatus cs;
    cs.stamp().cycle(cycles_);
    cs.stamp().time_ns(time_ns_);
    cs.mode(mode_);
    const bool active = running_ != 0 && time_ns_ <= end_ns_ + kFakeStepNs;
    cs.trajectory_id(active ? running_ : 0);
    cs.error_x(active ? kFakeErrorX : 0.0);
    cs.error_y(active ? kFakeErrorY : 0.0);
    cs.rms_error(0.005);
    cs.max_error(0.005);
    cs.cycles(cycles_);
    status_writer_.write(cs);
    msg::DriveCommand dc;
    dc.stamp().cycle(cycles_);
    dc.joint({0, 1, 2});
    dc.torque({0.0, 0.0, 0.0});
    command_writer_.write(dc);
  }

 private:
  dds::Writer<msg::ControllerStatus> status_writer_;
  dds::Writer<msg::DriveCommand> command_writer_;
  dds::Reader<msg::Trajectory> traj_reader_;
  dds::Reader<msg::SupervisorState> state_reader_;
  std::vector<msg::Trajectory> known_;
  std::uint32_t running_ = 0;
  std::int64_t time_ns_ = 0;
  std::int64_t end_ns_ = 0;
  std::uint64_t cycles_ = 0;
  msg::Mode mode_ = msg::MODE_READY;
};

/// The fake gateway's fixed latency figures (what the demo report must reproduce).
inline constexpr double kFakeP50 = 111.5, kFakeP99 = 222.5, kFakeP999 = 333.5, kFakeMax = 444.5;
inline constexpr unsigned long long kFakeLateCycles = 7;
/// The fake gateway's last rejected command: stale, for cycle 40 at cycle 42.
inline constexpr unsigned long long kFakeRejectedCommandCycle = 40;

class FakeGateway {
 public:
  FakeGateway(dds::Participant& p, bool lockstep = false)
      : js_writer_(p, dds::kJointStateTopic,
                   lockstep ? "joint_state_lockstep_writer" : "joint_state_writer"),
        status_writer_(p, dds::kDriveStatusTopic, "drive_status_writer"),
        op_reader_(p, dds::kOperatorCommandTopic, "operator_command_reader"),
        cmd_reader_(p, dds::kDriveCommandTopic,
                    lockstep ? "drive_command_lockstep_reader" : "drive_command_reader") {}

  void step() {
    ++cycle_;
    msg::JointState js;
    js.stamp().cycle(cycle_);
    js.stamp().time_ns(static_cast<std::int64_t>(cycle_) * kFakeStepNs);
    js.joint({0, 1, 2});
    js.position({0.1, 0.2, 0.3});
    js_writer_.write(js);
    // The drives follow enable / disable / estop, as the real gateways' do; the status goes out
    // on change and every 10 cycles.
    msg::OperatorCommand op;
    bool changed = false;
    while (op_reader_.take(op)) {
      const bool was = enabled_;
      if (op.action() == msg::OPERATOR_ENABLE) enabled_ = true;
      if (op.action() == msg::OPERATOR_DISABLE || op.action() == msg::OPERATOR_ESTOP)
        enabled_ = false;
      changed = changed || was != enabled_;
    }
    msg::DriveCommand dc;
    while (cmd_reader_.take(dc)) {
    }
    if (cycle_ % 10 == 1 || changed) {
      msg::DriveStatus ds;
      ds.cycle(cycle_);
      ds.joint({0, 1, 2});
      const msg::DriveState st = enabled_ ? msg::DRIVE_ENABLED : msg::DRIVE_DISABLED;
      ds.state({st, st, st});
      ds.cycles(cycle_);
      ds.latency_p50_us(kFakeP50);
      ds.latency_p99_us(kFakeP99);
      ds.latency_p999_us(kFakeP999);
      ds.latency_max_us(kFakeMax);
      ds.late_cycles(kFakeLateCycles);
      ds.rejected_commands(1);
      ds.last_rejection("stale");
      ds.last_rejected_command_cycle(kFakeRejectedCommandCycle);
      ds.last_rejection_cycle(kFakeRejectedCommandCycle + 2);
      status_writer_.write(ds);
    }
  }
  std::uint64_t cycle() const { return cycle_; }

 private:
  dds::Writer<msg::JointState> js_writer_;
  dds::Writer<msg::DriveStatus> status_writer_;
  dds::Reader<msg::OperatorCommand> op_reader_;
  dds::Reader<msg::DriveCommand> cmd_reader_;
  std::uint64_t cycle_ = 0;
  bool enabled_ = false;
};

class FakeEstimator {
 public:
  FakeEstimator(dds::Participant& p, bool lockstep = false)
      : ee_writer_(p, dds::kEeStateTopic,
                   lockstep ? "ee_state_lockstep_writer" : "ee_state_writer"),
        js_reader_(p, dds::kJointStateTopic,
                   lockstep ? "joint_state_lockstep_reader" : "joint_state_reader") {}

  void step() {
    msg::JointState js;
    while (js_reader_.take(js)) {
    }
    ++cycle_;
    msg::EndEffectorState ee;
    ee.stamp().cycle(cycle_);
    ee.stamp().time_ns(static_cast<std::int64_t>(cycle_) * kFakeStepNs);
    ee.valid(true);
    ee.x(0.30);
    ee.y(0.0);
    ee.sigma_min(2.5);
    ee_writer_.write(ee);
  }

 private:
  dds::Writer<msg::EndEffectorState> ee_writer_;
  dds::Reader<msg::JointState> js_reader_;
  std::uint64_t cycle_ = 0;
};

}  // namespace pkm::test
