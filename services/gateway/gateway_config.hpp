#pragma once
// The `gateway:` section of the configuration: what both gateways (the plant simulator and the
// CiA 402 drives on CAN) share, the loop's clock and the safety rules' thresholds.

#include <string>

#include <Eigen/Core>

namespace pkm::svc {

struct GatewayConfig {
  double period = 1e-3;  ///< s
  int substeps = 4;      ///< RK4 steps per period (the plant backend)
  int watchdog_cycles = 5;
  int stale_cycles = 2;
  double reject_factor = 2.0;          ///< |tau| above this x limit is rejected, not clamped
  double lockstep_timeout = 0.2;       ///< s of wall time to wait for a command in lock-step
  Eigen::Vector2d initial{0.30, 0.0};  ///< the plant backend's start, m
  double status_period = 0.1;          ///< s between drive_status heartbeats
  double encoder_noise = 0.0;          ///< rad (standard deviation; the plant backend)
  unsigned seed = 1;
};

/// The `gateway:` section (optional; absent keys keep their defaults). Throws ConfigError naming
/// the file and key.
GatewayConfig loadGatewayConfig(const std::string& path);

}  // namespace pkm::svc
