#pragma once
// The IDL Trajectory as a plan (trajectory_request.hpp): the conversion, and makePlan on the
// sample as it came off the wire.

#include <pkm_msgs.h>

#include "trajectory_request.hpp"

namespace pkm::svc {

TrajectoryRequest toRequest(const msg::Trajectory& r);

/// makePlan(toRequest(request), X_now, approach_speed).
TrajectoryPlan makePlan(const msg::Trajectory& request, const Eigen::Vector2d& X_now,
                        double approach_speed = 0.1);

}  // namespace pkm::svc
