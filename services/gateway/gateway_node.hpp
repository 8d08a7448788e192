#pragma once
// The gateway: the stack's clock and the last safety barrier before the hardware (DESIGN.md,
// "Safety chain"), written once over a GatewayBackend (gateway_backend.hpp). Each cycle it
// takes the drive commands (CommandGuard: clamp, reject non-finite, hostile, stale or repeated
// ones), the operator's commands and the supervisor's state (OperatorGate), ticks the watchdog
// (zero torque / quick stop after watchdog_cycles without a valid command), hands the backend
// the cycle's torque, reads the state back and publishes one joint_state; drive_status on
// change and every status_period. The command computed from cycle k is applied from cycle k+1.
// Real-time mode runs to absolute deadlines; lock-step mode advances one cycle when the command
// for the current cycle has arrived, or after lockstep_timeout.

#include <atomic>
#include <memory>

#include "gateway_backend.hpp"
#include "gateway_config.hpp"
#include "gateway_safety.hpp"
#include "pkm/model/mechanism.hpp"
#include "service_main.hpp"

namespace pkm::svc {

struct GatewayIdentity {
  const char* service;  ///< the participant's name, "pkm-sim-gateway"
  const char* log;      ///< the log's node name, "sim-gateway"
};

class GatewayNode {
 public:
  /// Creates the DDS endpoints. Throws when an actuated joint has no drive (its limits).
  GatewayNode(const GatewayIdentity& id, const model::Mechanism& m, const GatewayConfig& cfg,
              const ServiceArgs& args, std::unique_ptr<GatewayBackend> backend);
  ~GatewayNode();
  /// Starts the backend, then runs until stop is set or max_cycles (0: unbounded) cycles have
  /// passed; on the way out the backend is shut down. Returns 0.
  int run(const std::atomic<bool>& stop, long long max_cycles);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The guard's limits from the mechanism's drives and the gateway section.
SafetyLimits gatewayLimits(const model::Mechanism& m, const GatewayConfig& cfg);

}  // namespace pkm::svc
