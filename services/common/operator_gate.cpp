#include "operator_gate.hpp"

namespace pkm::svc {

OperatorGate::Outcome OperatorGate::onOperator(const msg::OperatorCommand& op) {
  if (static_cast<std::uint32_t>(op.action()) >
      static_cast<std::uint32_t>(msg::OPERATOR_CLEAR_FAULTED)) {
    ++rejected_;
    return Outcome::kRejected;
  }
  if (has_op_ && op.sequence_number() == last_sequence_) return Outcome::kRepeat;
  if (op.action() == msg::OPERATOR_MARK_FAULTED || op.action() == msg::OPERATOR_CLEAR_FAULTED) {
    bool found = false;
    for (int k = 0; k < n_; ++k) {
      if (joints_[static_cast<std::size_t>(k)] == op.joint()) {
        faulted_[static_cast<std::size_t>(k)] = op.action() == msg::OPERATOR_MARK_FAULTED;
        found = true;
      }
    }
    if (!found) {
      ++rejected_;
      return Outcome::kRejected;
    }
  }
  has_op_ = true;
  last_sequence_ = op.sequence_number();
  switch (op.action()) {
    case msg::OPERATOR_ENABLE:
      if (!estop_) {
        enabled_ = true;
        reason_ = "enabled by the operator";
      }
      return Outcome::kApplied;
    case msg::OPERATOR_DISABLE:
      enabled_ = false;
      reason_ = "disabled by the operator";
      return Outcome::kApplied;
    case msg::OPERATOR_ESTOP:
      estop_ = true;
      enabled_ = false;
      reason_ = "operator emergency stop";
      return Outcome::kApplied;
    case msg::OPERATOR_RESET:
      estop_ = false;
      reason_ = "reset by the operator";
      return Outcome::kReset;
    default:
      return Outcome::kApplied;  // HOLD is the supervisor's and controller's; faults above
  }
}

const char* OperatorGate::describe(msg::OperatorAction action) {
  switch (action) {
    case msg::OPERATOR_ENABLE:
      return "operator command taken: enable";
    case msg::OPERATOR_DISABLE:
      return "operator command taken: disable";
    case msg::OPERATOR_HOLD:
      return "operator command taken: hold";
    case msg::OPERATOR_ESTOP:
      return "operator command taken: emergency stop";
    case msg::OPERATOR_RESET:
      return "operator command taken: reset";
    case msg::OPERATOR_MARK_FAULTED:
      return "operator command taken: mark a drive faulted";
    case msg::OPERATOR_CLEAR_FAULTED:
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

OperatorGate::Outcome OperatorGate::onSupervisorState(const msg::SupervisorState& s) {
  if (static_cast<std::uint32_t>(s.mode()) > static_cast<std::uint32_t>(msg::MODE_FAULT)) {
    return Outcome::kRejected;
  }
  const bool stop_mode = s.mode() == msg::MODE_ESTOP || s.mode() == msg::MODE_FAULT;
  const bool was_stop = last_sup_mode_ == msg::MODE_ESTOP || last_sup_mode_ == msg::MODE_FAULT;
  last_sup_mode_ = s.mode();
  if (!stop_mode || was_stop) return Outcome::kRepeat;
  const bool latched_now = !estop_;
  estop_ = true;
  enabled_ = false;
  if (latched_now) reason_ = "supervisor mode ESTOP/FAULT: drives disabled";
  return latched_now ? Outcome::kApplied : Outcome::kRepeat;
}

}  // namespace pkm::svc
