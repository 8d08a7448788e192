#include "trajectory_request.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pkm::svc {

void TrajectoryPlan::sample(double t, ctl::TrajectorySample& out) const noexcept {
  if (approach && t < approach_time) {
    approach->sample(t, out);
    return;
  }
  motion->sample(t - approach_time, out);
}

namespace {
void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string(what) + " is not finite");
}
}  // namespace

TrajectoryPlan makePlan(const TrajectoryRequest& r, const Eigen::Vector2d& X_now,
                        double approach_speed) {
  TrajectoryPlan plan;
  plan.id = r.id;
  requireFinite(r.duration, "duration");
  requireFinite(r.centre.x(), "center_x");
  requireFinite(r.centre.y(), "center_y");
  requireFinite(r.radius, "radius");
  requireFinite(r.frequency, "frequency");
  if (r.duration < 0.0) throw std::invalid_argument("duration is negative");
  const Eigen::Vector2d c = r.centre;
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d start = X_now;
  switch (r.kind) {
    case TrajectoryKind::kHold:
      start = c;
      plan.motion = ctl::Trajectory(ctl::HoldTrajectory(c));
      plan.motion_duration = r.duration > 0 ? r.duration : inf;
      plan.end_point = c;
      break;
    case TrajectoryKind::kPointToPoint: {
      const double T =
          r.duration > 0 ? r.duration : std::max(0.5, (c - X_now).norm() / approach_speed * 1.9);
      plan.motion = ctl::Trajectory(ctl::PointToPointTrajectory(X_now, c, T));
      plan.motion_duration = T;
      plan.end_point = c;
      break;
    }
    case TrajectoryKind::kCircle: {
      if (!(r.radius > 0.0)) throw std::invalid_argument("circle radius must be positive");
      if (r.frequency == 0.0) throw std::invalid_argument("circle frequency must not be zero");
      ctl::CircleTrajectory::Params p;
      p.centre = c;
      p.radius = r.radius;
      p.frequency = r.frequency;
      const Eigen::Vector2d d = X_now - c;
      p.start_angle = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
      p.duration = r.duration > 0 ? r.duration : inf;
      if (p.duration < 2 * p.ramp_time) p.ramp_time = p.duration / 2;
      start = c + p.radius * Eigen::Vector2d(std::cos(p.start_angle), std::sin(p.start_angle));
      plan.motion = ctl::Trajectory(ctl::CircleTrajectory(p));
      plan.motion_duration = p.duration;
      ctl::TrajectorySample end;
      if (std::isfinite(p.duration)) {
        plan.motion->sample(p.duration, end);
        plan.end_point = end.p;
      }
      break;
    }
    default:
      throw std::invalid_argument("unsupported trajectory kind " +
                                  std::to_string(static_cast<int>(r.kind)));
  }
  const double gap = (start - X_now).norm();
  if (gap > 1e-4) {
    plan.approach_time = std::max(0.5, 1.9 * gap / approach_speed);
    plan.approach = ctl::Trajectory(ctl::PointToPointTrajectory(X_now, start, plan.approach_time));
  }
  return plan;
}

}  // namespace pkm::svc
