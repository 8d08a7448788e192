#include "dds_commander.hpp"

#include <algorithm>
#include <iostream>
#include <stdexcept>

#include "dds_message_json.hpp"

namespace pkm::stack_client {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// How long a command waits for its readers' acknowledgments before it exits anyway.
constexpr std::chrono::milliseconds kAckWait = 1000ms;

std::uint64_t wallClockNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

bool hasJoint(const msg::SupervisorState& s, int joint) {
  const auto& a = s.active_joints();
  return std::find(a.begin(), a.end(), joint) != a.end();
}

std::string seconds(std::chrono::milliseconds t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", static_cast<double>(t.count()) / 1000.0);
  return buf;
}

}  // namespace

bool reflectsOperatorAction(msg::OperatorAction action, int joint, const msg::SupervisorState& s) {
  const msg::Mode m = s.mode();
  switch (action) {
    case msg::OPERATOR_ENABLE:  // operational: idle (READY), on a trajectory, or degraded
      return m == msg::MODE_READY || m == msg::MODE_RUNNING || m == msg::MODE_DEGRADED;
    case msg::OPERATOR_DISABLE:
      return m == msg::MODE_READY || m == msg::MODE_INIT;
    case msg::OPERATOR_HOLD:
      return m == msg::MODE_HOLD;
    case msg::OPERATOR_ESTOP:
      return m == msg::MODE_ESTOP;
    case msg::OPERATOR_RESET:
      return m != msg::MODE_ESTOP && m != msg::MODE_FAULT;
    case msg::OPERATOR_MARK_FAULTED:
      return !hasJoint(s, joint);
    case msg::OPERATOR_CLEAR_FAULTED:
      return hasJoint(s, joint);
  }
  return false;
}

bool gatewayReflects(msg::OperatorAction action, const msg::DriveStatus& s) {
  if (action != msg::OPERATOR_ENABLE && action != msg::OPERATOR_DISABLE) return true;
  int taken = 0, disabled = 0;
  for (const auto st : s.state()) {
    if (st == msg::DRIVE_ENABLED || st == msg::DRIVE_QUICK_STOP) ++taken;
    if (st == msg::DRIVE_DISABLED) ++disabled;
  }
  return action == msg::OPERATOR_ENABLE ? taken > 0 && disabled == 0 : taken == 0;
}

namespace {
std::string driveStates(const msg::DriveStatus& s) {
  std::string out;
  for (const auto st : s.state()) {
    out += (out.empty() ? "" : ",") + std::string(st == msg::DRIVE_ENABLED      ? "ENABLED"
                                                  : st == msg::DRIVE_DISABLED   ? "DISABLED"
                                                  : st == msg::DRIVE_QUICK_STOP ? "QUICK_STOP"
                                                  : st == msg::DRIVE_FAULT      ? "FAULT"
                                                                                : "?");
  }
  return out;
}
}  // namespace

Commander::Commander(dds::Participant& participant, std::chrono::milliseconds timeout)
    : participant_(participant),
      timeout_(timeout),
      state_reader_(participant, dds::kSupervisorStateTopic, "supervisor_state_reader") {}

bool Commander::pollState(Clock::time_point until) {
  msg::SupervisorState s;
  while (true) {
    if (state_reader_.take(s)) {
      last_state_ = s;
      return true;
    }
    const auto now = Clock::now();
    if (now >= until || (stop_ != nullptr && stop_->load())) return false;
    state_reader_.wait(std::min<Clock::duration>(until - now, 50ms));
  }
}

msg::SupervisorState Commander::waitForSupervisor(dds::WriterBase& writer, const char* what) {
  const auto until = Clock::now() + timeout_;
  while (!last_state_) {
    if (!pollState(until)) {
      throw std::runtime_error("no supervisor on DDS domain " +
                               std::to_string(participant_.domain()) + ": no " +
                               dds::kSupervisorStateTopic + " within " + seconds(timeout_) +
                               " (is the stack running? pkm launch sim starts it)");
    }
  }
  while (writer.status().matched.load() < 1) {
    if (Clock::now() >= until || (stop_ != nullptr && stop_->load())) {
      throw std::runtime_error(std::string("the supervisor is there but no reader of ") + what +
                               " matched within " + seconds(timeout_));
    }
    pollState(std::min(until, Clock::now() + 20ms));
  }
  return *last_state_;
}

OperatorResult Commander::operate(msg::OperatorAction action, int joint) {
  if (!op_writer_) {
    op_writer_.emplace(participant_, dds::kOperatorCommandTopic, "operator_command_writer");
  }
  const bool needs_gateway = !gatewayReflects(action, msg::DriveStatus{});
  if (!status_reader_) {
    status_reader_.emplace(participant_, dds::kDriveStatusTopic, "drive_status_reader");
  }
  waitForSupervisor(*op_writer_, dds::kOperatorCommandTopic);
  // A gateway on the domain (its drive_status writer matched) reads operator_command too. A
  // command written before its reader matched ours never reaches it, and the supervisor's
  // confirmation alone does not show that: seen across hosts, a `pkm reset` from a command
  // line started after the link came back reset the supervisor and not the gateway's latch.
  // The gateway's participant may be discovered after the supervisor's: give it a second.
  {
    const auto until = Clock::now() + std::min<Clock::duration>(timeout_, 1s);
    while (status_reader_->status().matched.load() < 1 && Clock::now() < until &&
           (stop_ == nullptr || !stop_->load())) {
      pollState(std::min(until, Clock::now() + 20ms));
    }
  }
  {
    const auto until = Clock::now() + timeout_;
    const int readers = 1 + (status_reader_->status().matched.load() > 0 ? 1 : 0);
    while (op_writer_->status().matched.load() < readers) {
      if (Clock::now() >= until || (stop_ != nullptr && stop_->load())) {
        throw std::runtime_error(std::string("the gateway is there but its reader of ") +
                                 dds::kOperatorCommandTopic + " did not match within " +
                                 seconds(timeout_));
      }
      pollState(std::min(until, Clock::now() + 20ms));
    }
  }
  msg::OperatorCommand cmd;
  cmd.sequence_number(wallClockNs());
  cmd.action(action);
  cmd.joint(joint);
  OperatorResult r;
  r.sequence_number = cmd.sequence_number();
  const auto until = Clock::now() + timeout_;
  auto next_send = Clock::now();
  bool supervisor_ok = false;
  while (true) {
    const auto now = Clock::now();
    if (now >= next_send) {
      if (!op_writer_->write(cmd)) throw std::runtime_error("cannot write the operator command");
      ++r.sends;
      next_send = now + 250ms;
    }
    if (now >= until || (stop_ != nullptr && stop_->load())) break;
    const bool fresh_state = pollState(std::min(until, next_send));
    if (fresh_state) supervisor_ok = reflectsOperatorAction(action, joint, *last_state_);
    if (needs_gateway) {
      msg::DriveStatus ds;
      while (status_reader_->take(ds)) last_status_ = ds;
    }
    const bool gateway_ok =
        !needs_gateway || (last_status_ && gatewayReflects(action, *last_status_));
    if (supervisor_ok && gateway_ok) {
      // Every matched reader (the gateway's too) has the command before this process exits
      // and takes its writer with it. Bounded and not an error: a reader that died stays
      // matched until its participant's lease ends and never acknowledges (an estop must not
      // wait for it).
      if (!op_writer_->waitForAcknowledgments(kAckWait)) {
        std::cerr << "pkm: warning: not every reader of " << dds::kOperatorCommandTopic
                  << " acknowledged the command within " << seconds(kAckWait)
                  << " (a peer that has just died?)\n";
      }
      r.state = *last_state_;
      return r;
    }
  }
  if (supervisor_ok) {
    throw std::runtime_error(
        std::string("the gateway did not confirm ") + operatorActionName(action) + " within " +
        seconds(timeout_) +
        (last_status_ ? ": drives " + driveStates(*last_status_) +
                            (last_status_->message().size() > 0
                                 ? " (" + last_status_->message().to_string() + ")"
                                 : std::string())
                      : std::string(": no ") + dds::kDriveStatusTopic + " from a gateway"));
  }
  const msg::Mode m = last_state_->mode();
  const bool latched = m == msg::MODE_ESTOP || m == msg::MODE_FAULT;
  throw std::runtime_error(
      std::string("the supervisor did not confirm ") + operatorActionName(action) + " within " +
      seconds(timeout_) + ": mode " + modeName(m) +
      (last_state_->reason().size() > 0 ? " (" + last_state_->reason().to_string() + ")"
                                        : std::string()) +
      (action == msg::OPERATOR_ENABLE && latched ? "; clear it with pkm reset first" : ""));
}

std::uint32_t Commander::freshTrajectoryId(std::uint32_t controller_trajectory_id) {
  if (!traj_writer_) traj_writer_.emplace(participant_, dds::kTrajectoryTopic, "trajectory_writer");
  const msg::SupervisorState s = waitForSupervisor(*traj_writer_, dds::kTrajectoryTopic);
  const std::uint32_t seen =
      std::max({s.accepted_trajectory(), s.rejected_trajectory(), controller_trajectory_id});
  // A floor from the wall clock (tenths of a second since 2023-11-14, ~6.5e8 in 2026) keeps
  // ids fresh across supervisor restarts and after the supervisor has cleared
  // accepted_trajectory (it ignores an id it has seen before).
  const auto tenths = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count() /
                      100;
  const auto floor = static_cast<std::uint32_t>((tenths - 17'000'000'000LL) & 0x7fffffff);
  const std::uint32_t id = std::max(seen + 1, floor);
  return id == 0 ? 1 : id;
}

Verdict Commander::submit(msg::Trajectory trajectory, int readers) {
  if (trajectory.id() == 0) trajectory.id(freshTrajectoryId());
  const std::uint32_t id = trajectory.id();
  // The controller's reader must have matched ours too: a trajectory written before it did
  // never reaches the controller, which then never runs what the supervisor accepted (seen
  // across hosts after a link came back).
  const auto match_until = Clock::now() + timeout_;
  while (traj_writer_->status().matched.load() < readers) {
    if (Clock::now() >= match_until || (stop_ != nullptr && stop_->load())) {
      throw std::runtime_error(std::string("the controller is there but its reader of ") +
                               dds::kTrajectoryTopic + " did not match within " +
                               seconds(timeout_));
    }
    pollState(std::min(match_until, Clock::now() + 20ms));
  }
  if (!traj_writer_->write(trajectory)) throw std::runtime_error("cannot write the trajectory");
  const auto verdict = waitForState([id](const msg::SupervisorState& s) {
    return s.accepted_trajectory() == id || s.rejected_trajectory() == id;
  });
  if (!verdict) {
    throw std::runtime_error("no verdict from the supervisor on trajectory " + std::to_string(id) +
                             " within " + seconds(timeout_));
  }
  Verdict v;
  v.id = id;
  v.state = *verdict;
  v.accepted = verdict->accepted_trajectory() == id;
  if (v.accepted && !traj_writer_->waitForAcknowledgments(kAckWait)) {
    std::cerr << "pkm: warning: not every reader of " << dds::kTrajectoryTopic
              << " acknowledged trajectory " << id << " within " << seconds(kAckWait)
              << " (a peer that has just died?)\n";
  }
  if (!v.accepted) {
    v.reason = verdict->reason().to_string();
    // The supervisor may say "trajectory <id> rejected: why"; keep the why.
    const std::string prefix = "trajectory " + std::to_string(id) + " rejected: ";
    if (v.reason.rfind(prefix, 0) == 0) v.reason.erase(0, prefix.size());
  }
  return v;
}

}  // namespace pkm::stack_client
