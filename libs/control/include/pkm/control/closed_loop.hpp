#pragma once
// The controller against the simulated plant (pkm::sim) in one process, no middleware:
// every period the encoders are read, the control step runs (FK -> controller ->
// distribution) and its torque is held by the plant's zero-order hold. As in the
// distributed stack (DESIGN.md: "the command computed from cycle k is applied at cycle k+1")
// the torque computed from the encoders latched at t_k is applied over
// [t_k + latency, t_k + latency + period] with latency = latency_cycles * period.
// Configuration-time / offline: allocates (the trace) and throws on bad input.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pkm/control/control_step.hpp"
#include "pkm/control/controller_config.hpp"
#include "pkm/control/trajectory.hpp"
#include "pkm/model/mechanism.hpp"
#include "pkm/sim/plant.hpp"
#include "pkm/sim/plant_interface.hpp"

namespace pkm::ctl {

struct ClosedLoopOptions {
  double duration = 5.0;         ///< s simulated
  int latency_cycles = 1;        ///< 0: applied at once; 1: at the next cycle (the DDS stack)
  std::uint64_t seed = 1;        ///< encoder noise seed
  double encoder_noise = 0.0;    ///< rad (standard deviation), before quantisation
  bool quantise = true;          ///< encoder quantisation (the drives' encoder_counts)
  int substeps = 4;              ///< plant RK4 substeps per period
  bool check_trajectory = true;  ///< reject a trajectory that fails checkTrajectory
  bool record_trace = true;
  sim::PlantKind plant = sim::PlantKind::kModel;  ///< the project's model or MuJoCo
};

struct ClosedLoopSample {
  double t = 0.0;
  Eigen::Vector2d X_d = Eigen::Vector2d::Zero();    ///< reference
  Eigen::Vector2d X = Eigen::Vector2d::Zero();      ///< true end-effector (plant)
  Eigen::Vector2d X_hat = Eigen::Vector2d::Zero();  ///< controller's estimate
  double error = 0.0;                               ///< |X_d - X|, m
  std::array<double, kin::kMaxJoints> tau{};        ///< commanded actuator torques, N m
  Status status = Status::kOk;
};

struct ClosedLoopResult {
  ControllerKind kind = ControllerKind::kKinematic;
  double rms_error = 0.0;           ///< m, over every cycle
  double max_error = 0.0;           ///< m
  std::vector<double> peak_torque;  ///< N m per actuator, max |commanded|
  long cycles = 0;
  /// Cycles per controller Status (index = static_cast<int>(Status)).
  std::array<long, 8> status_counts{};
  kin::Status plant_status = kin::Status::kOk;  ///< not kOk: the plant stopped early
  std::vector<ClosedLoopSample> trace;
};

/// Runs the closed loop from rest at the trajectory's start point. Throws
/// std::invalid_argument when the trajectory is rejected or the plant cannot start there.
ClosedLoopResult runClosedLoop(const model::Mechanism& m, ControllerKind kind,
                               const ControllerConfig& cfg, const Trajectory& trajectory,
                               const ClosedLoopOptions& options = {});

}  // namespace pkm::ctl
