#pragma once
// From a trajectory request (plain type; the IDL Trajectory converts to it in
// libs/dds/convert.hpp) to what the controller runs: an approach segment from where the
// end-effector is (minimum-jerk, when it is not already at the start) followed by the
// requested motion. The supervisor checks exactly this plan before the controller may run it.

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "pkm/control/trajectory.hpp"

namespace pkm::svc {

/// The kinds of a request; the values are those of the IDL's TrajectoryKind. Any other value
/// may be held (a request from the wire) and is refused by makePlan.
enum class TrajectoryKind : std::uint32_t { kHold = 0, kPointToPoint = 1, kCircle = 2 };

struct TrajectoryRequest {
  std::uint32_t id = 0;
  TrajectoryKind kind = TrajectoryKind::kHold;
  double duration = 0.0;  ///< s; 0: the kind's default (hold and circle: until replaced)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m: hold point, target or circle centre
  double radius = 0.0;                               ///< m (circle)
  double frequency = 0.0;                            ///< Hz (circle; negative: clockwise)
};

struct TrajectoryPlan {
  std::uint32_t id = 0;
  std::optional<ctl::Trajectory> approach;  ///< from X_now to the start, [0, approach_time]
  double approach_time = 0.0;
  std::optional<ctl::Trajectory> motion;  ///< from approach_time on
  double motion_duration = 0.0;           ///< s (infinite: until replaced)
  Eigen::Vector2d end_point = Eigen::Vector2d::Zero();

  /// The reference at t seconds after the plan started. Real-time safe.
  void sample(double t, ctl::TrajectorySample& out) const noexcept;
  double duration() const { return approach_time + motion_duration; }
};

/// Builds the plan; throws std::invalid_argument with the reason for a malformed request
/// (non-finite numbers, radius <= 0, frequency = 0, unknown kind ...). Allocates: an event,
/// never a cycle.
TrajectoryPlan makePlan(const TrajectoryRequest& request, const Eigen::Vector2d& X_now,
                        double approach_speed = 0.1);

}  // namespace pkm::svc
