#include "operator_gate.hpp"

namespace pkm::svc {

OperatorGate::Outcome OperatorGate::onOperator(const OperatorCommandSample& op) {
  if (static_cast<std::uint32_t>(op.action) > kLastOperatorAction) {
    ++rejected_;
    return Outcome::kRejected;
  }
  if (has_op_ && op.sequence_number == last_sequence_) return Outcome::kRepeat;
  if (op.action == OperatorAction::kMarkFaulted || op.action == OperatorAction::kClearFaulted) {
    bool found = false;
    for (int k = 0; k < n_; ++k) {
      if (joints_[static_cast<std::size_t>(k)] == op.joint) {
        faulted_[static_cast<std::size_t>(k)] = op.action == OperatorAction::kMarkFaulted;
        found = true;
      }
    }
    if (!found) {
      ++rejected_;
      return Outcome::kRejected;
    }
  }
  has_op_ = true;
  last_sequence_ = op.sequence_number;
  switch (op.action) {
    case OperatorAction::kEnable:
      if (!estop_) {
        enabled_ = true;
        reason_ = "enabled by the operator";
      }
      return Outcome::kApplied;
    case OperatorAction::kDisable:
      enabled_ = false;
      reason_ = "disabled by the operator";
      return Outcome::kApplied;
    case OperatorAction::kEstop:
      estop_ = true;
      enabled_ = false;
      reason_ = "operator emergency stop";
      return Outcome::kApplied;
    case OperatorAction::kReset:
      estop_ = false;
      reason_ = "reset by the operator";
      return Outcome::kReset;
    default:
      return Outcome::kApplied;  // HOLD is the supervisor's and controller's; faults above
  }
}

const char* OperatorGate::describe(OperatorAction action) {
  switch (action) {
    case OperatorAction::kEnable:
      return "operator command taken: enable";
    case OperatorAction::kDisable:
      return "operator command taken: disable";
    case OperatorAction::kHold:
      return "operator command taken: hold";
    case OperatorAction::kEstop:
      return "operator command taken: emergency stop";
    case OperatorAction::kReset:
      return "operator command taken: reset";
    case OperatorAction::kMarkFaulted:
      return "operator command taken: mark a drive faulted";
    case OperatorAction::kClearFaulted:
      return "operator command taken: clear a drive's fault mark";
  }
  return "operator command taken";
}

bool OperatorGate::onSupervisorAlive(bool alive) {
  if (alive) supervisor_seen_ = true;
  if (!supervisor_seen_ || alive || estop_) return false;
  estop_ = true;
  enabled_ = false;
  reason_ = "supervisor lost (liveliness): drives disabled";
  return true;
}

OperatorGate::Outcome OperatorGate::onSupervisorState(Mode mode) {
  if (static_cast<std::uint32_t>(mode) > kLastMode) {
    return Outcome::kRejected;
  }
  const bool stop_mode = mode == Mode::kEstop || mode == Mode::kFault;
  const bool was_stop = last_sup_mode_ == Mode::kEstop || last_sup_mode_ == Mode::kFault;
  last_sup_mode_ = mode;
  if (!stop_mode || was_stop) return Outcome::kRepeat;
  const bool latched_now = !estop_;
  estop_ = true;
  enabled_ = false;
  if (latched_now) reason_ = "supervisor mode ESTOP/FAULT: drives disabled";
  return latched_now ? Outcome::kApplied : Outcome::kRepeat;
}

}  // namespace pkm::svc
