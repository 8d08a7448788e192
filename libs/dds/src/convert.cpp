#include "pkm/dds/convert.hpp"

#include <algorithm>

namespace pkm::dds {

namespace {

// The plain enums carry the IDL's values, so that conversion is by value.
static_assert(static_cast<std::uint32_t>(msg::DRIVE_DISABLED) ==
                  static_cast<std::uint32_t>(svc::DriveState::kDisabled) &&
              static_cast<std::uint32_t>(msg::DRIVE_ENABLED) ==
                  static_cast<std::uint32_t>(svc::DriveState::kEnabled) &&
              static_cast<std::uint32_t>(msg::DRIVE_QUICK_STOP) ==
                  static_cast<std::uint32_t>(svc::DriveState::kQuickStop) &&
              static_cast<std::uint32_t>(msg::DRIVE_FAULT) ==
                  static_cast<std::uint32_t>(svc::DriveState::kFault));
static_assert(
    static_cast<std::uint32_t>(msg::MODE_INIT) == static_cast<std::uint32_t>(svc::Mode::kInit) &&
    static_cast<std::uint32_t>(msg::MODE_READY) == static_cast<std::uint32_t>(svc::Mode::kReady) &&
    static_cast<std::uint32_t>(msg::MODE_RUNNING) ==
        static_cast<std::uint32_t>(svc::Mode::kRunning) &&
    static_cast<std::uint32_t>(msg::MODE_DEGRADED) ==
        static_cast<std::uint32_t>(svc::Mode::kDegraded) &&
    static_cast<std::uint32_t>(msg::MODE_HOLD) == static_cast<std::uint32_t>(svc::Mode::kHold) &&
    static_cast<std::uint32_t>(msg::MODE_ESTOP) == static_cast<std::uint32_t>(svc::Mode::kEstop) &&
    static_cast<std::uint32_t>(msg::MODE_FAULT) == static_cast<std::uint32_t>(svc::Mode::kFault) &&
    static_cast<std::uint32_t>(msg::MODE_FAULT) == svc::kLastMode);
static_assert(static_cast<std::uint32_t>(msg::OPERATOR_ENABLE) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kEnable) &&
              static_cast<std::uint32_t>(msg::OPERATOR_DISABLE) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kDisable) &&
              static_cast<std::uint32_t>(msg::OPERATOR_HOLD) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kHold) &&
              static_cast<std::uint32_t>(msg::OPERATOR_ESTOP) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kEstop) &&
              static_cast<std::uint32_t>(msg::OPERATOR_RESET) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kReset) &&
              static_cast<std::uint32_t>(msg::OPERATOR_MARK_FAULTED) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kMarkFaulted) &&
              static_cast<std::uint32_t>(msg::OPERATOR_CLEAR_FAULTED) ==
                  static_cast<std::uint32_t>(svc::OperatorAction::kClearFaulted) &&
              static_cast<std::uint32_t>(msg::OPERATOR_CLEAR_FAULTED) == svc::kLastOperatorAction);
static_assert(static_cast<std::uint32_t>(msg::TRAJECTORY_HOLD) ==
                  static_cast<std::uint32_t>(svc::TrajectoryKind::kHold) &&
              static_cast<std::uint32_t>(msg::TRAJECTORY_POINT_TO_POINT) ==
                  static_cast<std::uint32_t>(svc::TrajectoryKind::kPointToPoint) &&
              static_cast<std::uint32_t>(msg::TRAJECTORY_CIRCLE) ==
                  static_cast<std::uint32_t>(svc::TrajectoryKind::kCircle));

template <typename T>
std::span<const T> view(const std::vector<T>& v) {
  return std::span<const T>(v.data(), v.size());
}

}  // namespace

svc::Stamp toStamp(const msg::CycleStamp& s) {
  return {s.cycle(), s.time_ns()};
}

svc::JointSample jointSample(const msg::JointState& js) {
  return {js.stamp().cycle(), view(js.joint()), view(js.position())};
}

void faultedJoints(const msg::JointState& js, std::vector<int>& joints) {
  joints.clear();
  const std::size_t n = std::min(js.joint().size(), js.drive_state().size());
  for (std::size_t k = 0; k < n; ++k) {
    if (js.drive_state()[k] == msg::DRIVE_FAULT) joints.push_back(js.joint()[k]);
  }
}

void faultCodesByJoint(const msg::DriveStatus& ds,
                       std::array<std::uint32_t, kin::kMaxJoints>& codes) {
  codes.fill(0U);
  const std::size_t n = std::min(ds.joint().size(), ds.fault_code().size());
  for (std::size_t k = 0; k < n; ++k) {
    const int j = ds.joint()[k];
    if (j >= 0 && j < kin::kMaxJoints) codes[static_cast<std::size_t>(j)] = ds.fault_code()[k];
  }
}

svc::DriveCommandView driveCommand(const msg::DriveCommand& cmd) {
  return {toStamp(cmd.stamp()), view(cmd.joint()), view(cmd.torque())};
}

svc::OperatorCommandSample operatorCommand(const msg::OperatorCommand& op) {
  return {op.sequence_number(), static_cast<svc::OperatorAction>(op.action()), op.joint()};
}

svc::SupervisorSample supervisorSample(const msg::SupervisorState& s) {
  return {static_cast<svc::Mode>(s.mode()), s.accepted_trajectory(), view(s.active_joints())};
}

svc::ControllerEstimate controllerEstimate(const msg::EndEffectorState& ee) {
  return {ee.valid(), Eigen::Vector2d(ee.x(), ee.y()), Eigen::Vector2d(ee.vx(), ee.vy()),
          ee.stamp().cycle(), ee.stamp().time_ns()};
}

svc::EstimateSample estimateSample(const msg::EndEffectorState& ee) {
  svc::EstimateSample e;
  e.valid = ee.valid() && ee.theta().size() <= static_cast<std::size_t>(kin::kMaxJoints);
  if (e.valid) {
    e.theta.resize(static_cast<Eigen::Index>(ee.theta().size()));
    for (std::size_t j = 0; j < ee.theta().size(); ++j) {
      e.theta(static_cast<Eigen::Index>(j)) = ee.theta()[j];
    }
  }
  e.X = Eigen::Vector2d(ee.x(), ee.y());
  e.residual = ee.residual();
  e.time_ns = ee.stamp().time_ns();
  return e;
}

svc::TrajectoryRequest trajectoryRequest(const msg::Trajectory& t) {
  svc::TrajectoryRequest q;
  q.id = t.id();
  q.kind = static_cast<svc::TrajectoryKind>(t.kind());
  q.duration = t.duration();
  q.centre = Eigen::Vector2d(t.center_x(), t.center_y());
  q.radius = t.radius();
  q.frequency = t.frequency();
  return q;
}

void sizeFor(std::span<const int> joints, msg::JointState& js) {
  js.joint().assign(joints.begin(), joints.end());
  js.position().assign(joints.size(), 0.0);
  js.velocity().assign(joints.size(), 0.0);
  js.torque().assign(joints.size(), 0.0);
  js.drive_state().assign(joints.size(), msg::DRIVE_DISABLED);
}

void sizeFor(std::span<const int> joints, msg::DriveStatus& ds) {
  ds.joint().assign(joints.begin(), joints.end());
  ds.state().assign(joints.size(), msg::DRIVE_DISABLED);
  ds.fault_code().assign(joints.size(), 0U);
}

void sizeFor(std::span<const int> joints, msg::DriveCommand& cmd) {
  cmd.joint().assign(joints.begin(), joints.end());
  cmd.torque().assign(joints.size(), 0.0);
}

void sizeFor(int num_joints, msg::EndEffectorState& ee) {
  ee.theta().assign(static_cast<std::size_t>(num_joints), 0.0);
  ee.theta_dot().assign(static_cast<std::size_t>(num_joints), 0.0);
}

msg::DriveState toMsg(svc::DriveState s) {
  return static_cast<msg::DriveState>(s);
}

msg::Mode toMsg(svc::Mode m) {
  return static_cast<msg::Mode>(m);
}

void toMsg(const svc::JointStateOut& in, msg::JointState& js) {
  js.stamp().cycle(in.stamp.cycle);
  js.stamp().time_ns(in.stamp.time_ns);
  const std::size_t n = js.joint().size();
  for (std::size_t k = 0; k < n; ++k) {
    js.position()[k] = in.position[k];
    js.velocity()[k] = in.velocity[k];
    js.torque()[k] = in.torque[k];
    js.drive_state()[k] = toMsg(in.state[k]);
  }
}

void toMsg(const svc::DriveStatusOut& in, msg::DriveStatus& ds) {
  ds.time_ns(in.time_ns);
  ds.cycle(in.cycle);
  const std::size_t n = ds.joint().size();
  for (std::size_t k = 0; k < n; ++k) {
    ds.state()[k] = toMsg(in.state[k]);
    ds.fault_code()[k] = in.fault_code[k];
  }
  ds.watchdog_tripped(in.watchdog_tripped);
  ds.rejected_commands(in.rejected_commands);
  ds.watchdog_trips(in.watchdog_trips);
  ds.cycles(in.cycles);
  ds.latency_p50_us(in.latency_p50_us);
  ds.latency_p99_us(in.latency_p99_us);
  ds.latency_p999_us(in.latency_p999_us);
  ds.latency_max_us(in.latency_max_us);
  ds.late_cycles(in.late_cycles);
  ds.message(in.message);
  ds.last_rejection(in.last_rejection);
  ds.last_rejected_command_cycle(in.last_rejected_command_cycle);
  ds.last_rejection_cycle(in.last_rejection_cycle);
  ds.last_command_cycle(in.last_command_cycle);
}

void toMsg(const svc::Stamp& stamp, const svc::Estimate& e, std::uint64_t rejected_inputs,
           msg::EndEffectorState& ee) {
  const ctl::EndEffectorState& s = *e.state;
  ee.stamp().cycle(stamp.cycle);
  ee.stamp().time_ns(stamp.time_ns);
  ee.valid(e.valid);
  ee.x(s.X.x());
  ee.y(s.X.y());
  ee.vx(s.X_dot.x());
  ee.vy(s.X_dot.y());
  const std::size_t n = ee.theta().size();
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    ee.theta()[j] = e.valid && i < s.q.size() ? s.q(i) : 0.0;
    ee.theta_dot()[j] = e.valid && i < s.qd.size() ? s.qd(i) : 0.0;
  }
  ee.residual(s.fk_residual);
  ee.sigma_min(e.sigma_min);
  ee.condition(e.condition);
  ee.rejected_inputs(rejected_inputs);
}

void toMsg(const svc::Stamp& stamp, const kin::ActuatorVector& tau, msg::DriveCommand& cmd) {
  cmd.stamp().cycle(stamp.cycle);
  cmd.stamp().time_ns(stamp.time_ns);
  const std::size_t n = std::min(cmd.torque().size(), static_cast<std::size_t>(tau.size()));
  for (std::size_t k = 0; k < n; ++k) cmd.torque()[k] = tau(static_cast<Eigen::Index>(k));
}

void toMsg(const svc::ControllerStatusOut& in, msg::ControllerStatus& status) {
  status.stamp().cycle(in.stamp.cycle);
  status.stamp().time_ns(in.stamp.time_ns);
  status.mode(toMsg(in.mode));
  status.trajectory_id(in.trajectory_id);
  status.error_x(in.error_x);
  status.error_y(in.error_y);
  status.rms_error(in.rms_error);
  status.max_error(in.max_error);
  status.cycles(in.cycles);
  status.saturated_cycles(in.saturated_cycles);
  status.rejected_inputs(in.rejected_inputs);
}

void toMsg(const svc::SupervisorStateOut& in, msg::SupervisorState& state) {
  state.time_ns(in.time_ns);
  state.sequence_number(in.sequence_number);
  state.mode(toMsg(in.mode));
  state.active_joints().assign(in.active_joints.begin(), in.active_joints.end());
  state.accepted_trajectory(in.accepted_trajectory);
  state.rejected_trajectory(in.rejected_trajectory);
  state.reason(in.reason);
}

void toMsg(const svc::SingularityOut& in, msg::SingularityStatus& s) {
  s.stamp().cycle(in.stamp.cycle);
  s.stamp().time_ns(in.stamp.time_ns);
  s.sigma_min(in.sigma_min);
  s.condition(in.condition);
  s.sigma_warn(in.sigma_warn);
  s.sigma_hold(in.sigma_hold);
  s.warning(in.warning);
  s.hold(in.hold);
}

}  // namespace pkm::dds
