#pragma once
// What both gateways (sim and CAN) do with the operator's commands and the supervisor's state
// (DESIGN.md, "Safety chain"): one place for the rules, so that the two cannot drift apart.
//  - an operator command with an out-of-range action, or MARK/CLEAR_FAULTED of a joint the
//    gateway does not drive, is rejected (and counted); the same sequence number twice is a
//    repeat (the commander re-sends until it sees the effect) and is ignored;
//  - ESTOP latches and disables; ENABLE is ignored while latched; RESET clears the latch
//    (the gateway then clears its own: watchdog, drive faults) but does not enable;
//  - the supervisor's transition into ESTOP / FAULT latches ESTOP; a later sample of the same
//    ESTOP (its heartbeat, after an operator reset) does not latch it again;
//  - a supervisor that was there and is gone (liveliness lost) latches ESTOP.
// Real-time safe: no allocation, reasons are string literals.

#include <array>
#include <cstdint>

#include "pkm/kinematics/types.hpp"
#include "stack_samples.hpp"

namespace pkm::svc {

class OperatorGate {
 public:
  enum class Outcome : std::uint8_t {
    kRejected,  ///< malformed: count it
    kRepeat,    ///< already applied
    kApplied,
    kReset,  ///< applied, and the gateway must clear its own latches
  };

  OperatorGate(int num_drives, const std::array<int, kin::kMaxJoints>& joints)
      : n_(num_drives), joints_(joints) {}

  Outcome onOperator(const OperatorCommandSample& op);
  /// "operator command taken: enable" etc., a string literal for the gateway's log.
  static const char* describe(OperatorAction action);
  /// Each cycle, with whether the supervisor's liveliness is asserted. True when this call
  /// latched ESTOP (the supervisor was lost).
  bool onSupervisorAlive(bool alive);
  /// The mode of one supervisor_state sample. kRejected for an out-of-range mode; kApplied
  /// when it latched ESTOP; kRepeat otherwise.
  Outcome onSupervisorState(Mode mode);

  /// The gateway is stopping: disabled, whatever came before.
  void shutDown() {
    enabled_ = false;
    reason_ = "gateway stopped";
  }

  bool enabled() const { return enabled_; }
  bool estop() const { return estop_; }
  /// Marked faulted by the operator (degraded mode): zero torque on that drive.
  bool faulted(int k) const { return faulted_[static_cast<std::size_t>(k)]; }
  /// Why the drives are (not) running, as far as the operator and supervisor go.
  const char* reason() const { return reason_; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  int n_;
  std::array<int, kin::kMaxJoints> joints_;
  std::array<bool, kin::kMaxJoints> faulted_{};
  bool enabled_ = false, estop_ = false, has_op_ = false, supervisor_seen_ = false;
  std::uint64_t last_sequence_ = 0, rejected_ = 0;
  Mode last_sup_mode_ = Mode::kInit;
  const char* reason_ = "disabled";
};

}  // namespace pkm::svc
