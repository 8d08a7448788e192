#pragma once
// What a gateway drives: the hardware side of GatewayNode (gateway_node.hpp), in the spirit of
// ros2_control's hardware interface: start, write the cycle's command, read the state, reset,
// shut down. Two backends: the plant simulator (services/sim-gateway) and the CiA 402 drives on
// CAN (services/drive-gateway). The node owns the loop, the clock, the command guard, the
// watchdog, the operator gate, the latency accounting and every DDS sample; a backend owns only
// its hardware and says, per drive, what state and fault it is in.
// Every call but start() and shutdown() runs in the cycle: no allocation, no exceptions, no
// blocking beyond the cycle's own exchange, and log events only through GatewayContext::log.

#include <array>
#include <atomic>
#include <cstdint>

#include "event_log.hpp"
#include "operator_gate.hpp"
#include "pkm/kinematics/types.hpp"
#include "stack_samples.hpp"

namespace pkm::svc {

/// What the node lends a backend for its events: the log, the cycle they belong to, and a flag
/// that publishes drive_status at the end of the cycle.
struct GatewayContext {
  EventLog& log;
  const std::uint64_t& cycle;
  bool& status_due;
  void event(Level level, const char* text, double a = 0.0, double b = 0.0) {
    log.push(level, text, cycle, a, b);
    status_due = true;
  }
};

/// The node's decision for the cycle, as a backend sees it.
struct GatewayCommand {
  const OperatorGate& gate;
  bool tripped = true;  ///< the watchdog holds the drives (no valid command lately)
  /// Torque per drive, N m: already zero for a drive that must not run (disabled, estop,
  /// watchdog, a drive marked or found faulted).
  const kin::ActuatorVector& torque;
};

/// The state after the cycle's exchange. A backend updates what it measured and leaves the rest:
/// position keeps its last valid value; velocity is the node's backward difference of position
/// where velocity_measured[k] is false.
struct GatewayFeedback {
  kin::ActuatorVector position;  ///< rad
  kin::ActuatorVector velocity;  ///< rad/s
  kin::ActuatorVector torque;    ///< N m, as applied or measured
  std::array<bool, kin::kMaxJoints> velocity_measured{};
};

class GatewayBackend {
 public:
  virtual ~GatewayBackend() = default;

  /// Brings the hardware up (a drive network's boot). False when stop was set first.
  virtual bool start(const std::atomic<bool>& stop, GatewayContext& ctx) = 0;
  /// The cycle's exchange: applies the command (the plant latches it for the next period; the
  /// drives get RPDOs and SYNC, and their TPDOs are awaited).
  virtual void write(const GatewayCommand& c, GatewayContext& ctx) = 0;
  /// The state the exchange produced (see GatewayFeedback).
  virtual void read(GatewayFeedback& fb) = 0;
  /// After joint_state is out: the plant integrates the period that has just begun.
  virtual void afterPublish(GatewayContext& /*ctx*/) {}
  /// While lock-step waits for a command (every few ms): the CAN side serves heartbeats.
  virtual void serviceIdle(GatewayContext& /*ctx*/) {}
  /// An operator reset: clear the backend's own latches (plant fault, drive faults).
  virtual void reset(GatewayContext& ctx) = 0;
  /// On the way out, the gate already shut: leave the hardware safe (zero torque, disabled).
  virtual void shutdown(GatewayContext& ctx) = 0;

  /// The backend's own fault of drive k (a failed plant step, a drive's health): no torque.
  virtual bool faulted(int k) const = 0;
  /// drive_state of drive k for joint_state and drive_status.
  virtual DriveState driveState(int k, const OperatorGate& gate, bool tripped) const = 0;
  /// drive_status.fault_code of drive k.
  virtual std::uint32_t faultCode(int k, const OperatorGate& gate) const = 0;
  /// drive_status.message: why nothing runs, or what is faulted. `reason` is the node's (the
  /// gate's or the watchdog's words). The text lives until the next call.
  virtual const char* statusMessage(const OperatorGate& gate, const char* reason) const = 0;
  /// What the watchdog does on this hardware, for the reason and the log (string literals).
  virtual const char* watchdogReason() const = 0;
  virtual const char* watchdogLogText() const = 0;
};

}  // namespace pkm::svc
