#include "trajectory_plan.hpp"

namespace pkm::svc {

TrajectoryRequest toRequest(const msg::Trajectory& r) {
  TrajectoryRequest q;
  q.id = r.id();
  q.kind = static_cast<TrajectoryKind>(r.kind());
  q.duration = r.duration();
  q.centre = Eigen::Vector2d(r.center_x(), r.center_y());
  q.radius = r.radius();
  q.frequency = r.frequency();
  return q;
}

TrajectoryPlan makePlan(const msg::Trajectory& request, const Eigen::Vector2d& X_now,
                        double approach_speed) {
  return makePlan(toRequest(request), X_now, approach_speed);
}

}  // namespace pkm::svc
