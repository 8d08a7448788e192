#include "dds_message_json.hpp"

#include <sstream>

namespace pkm::stack_client {

namespace {

template <class E, std::size_t N>
const char* nameOf(E value, const char* const (&names)[N]) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "?";
}

Json stampJson(const msg::CycleStamp& s) {
  return {{"cycle", s.cycle()}, {"time_ns", s.time_ns()}};
}

Json driveStates(const std::vector<msg::DriveState>& v) {
  Json out = Json::array();
  for (auto s : v) out.push_back(driveStateName(s));
  return out;
}

}  // namespace

const char* modeName(msg::Mode m) {
  static const char* const names[] = {"INIT", "READY", "RUNNING", "DEGRADED",
                                      "HOLD", "ESTOP", "FAULT"};
  return nameOf(m, names);
}

const char* driveStateName(msg::DriveState s) {
  static const char* const names[] = {"DISABLED", "ENABLED", "QUICK_STOP", "FAULT"};
  return nameOf(s, names);
}

const char* trajectoryKindName(msg::TrajectoryKind k) {
  static const char* const names[] = {"HOLD", "POINT_TO_POINT", "CIRCLE", "WAYPOINTS"};
  return nameOf(k, names);
}

const char* operatorActionName(msg::OperatorAction a) {
  static const char* const names[] = {"ENABLE", "DISABLE",      "HOLD",         "ESTOP",
                                      "RESET",  "MARK_FAULTED", "CLEAR_FAULTED"};
  return nameOf(a, names);
}

Json toJson(const msg::JointState& s) {
  return {{"stamp", stampJson(s.stamp())}, {"joint", s.joint()},
          {"position", s.position()},      {"velocity", s.velocity()},
          {"torque", s.torque()},          {"drive_state", driveStates(s.drive_state())}};
}

Json toJson(const msg::EndEffectorState& s) {
  return {{"stamp", stampJson(s.stamp())},
          {"valid", s.valid()},
          {"x", s.x()},
          {"y", s.y()},
          {"vx", s.vx()},
          {"vy", s.vy()},
          {"theta", s.theta()},
          {"theta_dot", s.theta_dot()},
          {"residual", s.residual()},
          {"sigma_min", s.sigma_min()},
          {"condition", s.condition()},
          {"rejected_inputs", s.rejected_inputs()}};
}

Json toJson(const msg::DriveCommand& s) {
  return {{"stamp", stampJson(s.stamp())}, {"joint", s.joint()}, {"torque", s.torque()}};
}

Json toJson(const msg::DriveStatus& s) {
  return {{"time_ns", s.time_ns()},
          {"cycle", s.cycle()},
          {"joint", s.joint()},
          {"state", driveStates(s.state())},
          {"fault_code", s.fault_code()},
          {"watchdog_tripped", s.watchdog_tripped()},
          {"rejected_commands", s.rejected_commands()},
          {"watchdog_trips", s.watchdog_trips()},
          {"cycles", s.cycles()},
          {"latency_p50_us", s.latency_p50_us()},
          {"latency_p99_us", s.latency_p99_us()},
          {"latency_p999_us", s.latency_p999_us()},
          {"latency_max_us", s.latency_max_us()},
          {"late_cycles", s.late_cycles()},
          {"message", s.message().to_string()},
          {"last_rejection", s.last_rejection().to_string()},
          {"last_rejected_command_cycle", s.last_rejected_command_cycle()},
          {"last_rejection_cycle", s.last_rejection_cycle()},
          {"last_command_cycle", s.last_command_cycle()}};
}

Json toJson(const msg::Trajectory& s) {
  return {{"id", s.id()},
          {"kind", trajectoryKindName(s.kind())},
          {"duration", s.duration()},
          {"center_x", s.center_x()},
          {"center_y", s.center_y()},
          {"radius", s.radius()},
          {"frequency", s.frequency()},
          {"waypoint_x", s.waypoint_x()},
          {"waypoint_y", s.waypoint_y()}};
}

Json toJson(const msg::SupervisorState& s) {
  return {{"time_ns", s.time_ns()},
          {"sequence_number", s.sequence_number()},
          {"mode", modeName(s.mode())},
          {"active_joints", s.active_joints()},
          {"accepted_trajectory", s.accepted_trajectory()},
          {"rejected_trajectory", s.rejected_trajectory()},
          {"reason", s.reason().to_string()}};
}

Json toJson(const msg::SingularityStatus& s) {
  return {{"stamp", stampJson(s.stamp())},
          {"sigma_min", s.sigma_min()},
          {"condition", s.condition()},
          {"sigma_warn", s.sigma_warn()},
          {"sigma_hold", s.sigma_hold()},
          {"warning", s.warning()},
          {"hold", s.hold()}};
}

Json toJson(const msg::OperatorCommand& s) {
  return {{"sequence_number", s.sequence_number()},
          {"action", operatorActionName(s.action())},
          {"joint", s.joint()}};
}

Json toJson(const msg::ControllerStatus& s) {
  return {{"stamp", stampJson(s.stamp())},
          {"mode", modeName(s.mode())},
          {"trajectory_id", s.trajectory_id()},
          {"error_x", s.error_x()},
          {"error_y", s.error_y()},
          {"rms_error", s.rms_error()},
          {"max_error", s.max_error()},
          {"cycles", s.cycles()},
          {"saturated_cycles", s.saturated_cycles()},
          {"rejected_inputs", s.rejected_inputs()}};
}

namespace {
void textOf(const Json& j, int indent, std::ostringstream& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    out << std::string(static_cast<std::size_t>(indent), ' ') << it.key() << ":";
    if (it->is_object()) {
      out << "\n";
      textOf(*it, indent + 2, out);
    } else {
      out << " " << (it->is_string() ? it->get<std::string>() : it->dump()) << "\n";
    }
  }
}
}  // namespace

std::string toText(const Json& sample) {
  std::ostringstream out;
  textOf(sample, 0, out);
  return out.str();
}

}  // namespace pkm::stack_client
