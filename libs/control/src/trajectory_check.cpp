#include "pkm/control/trajectory_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::ctl {

namespace {

std::string where(double t, const Eigen::Vector2d& X) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "at t = %.3f s, X = (%.4f, %.4f) m: ", t, X.x(), X.y());
  return buf;
}

std::string number(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// "value<unit> < limit<unit>" with as many significant digits (3 at least) as it takes for
// the printed numbers to compare as the values do: 0.99996 and 1 must not both read "1".
std::string belowLimit(double value, double limit, const std::string& unit) {
  int digits = 3;
  while (digits < 17 && !(std::strtod(number(value, digits).c_str(), nullptr) <
                          std::strtod(number(limit, digits).c_str(), nullptr))) {
    ++digits;
  }
  return number(value, digits) + unit + " < " + number(limit, digits) + unit;
}

}  // namespace

TrajectoryCheck checkTrajectory(const kin::Geometry& g, const Trajectory& trajectory,
                                const TrajectoryLimits& limits) {
  TrajectoryCheck check;
  check.min_chain_margin = std::numeric_limits<double>::infinity();
  check.min_singular_value = std::numeric_limits<double>::infinity();
  const double horizon = trajectory.checkHorizon();
  if (!std::isfinite(horizon)) {
    check.reason = "the trajectory has no finite horizon to check";
    return check;
  }
  if (!(limits.sample_period > 0.0)) {
    check.reason = "the check's sample period must be positive";
    return check;
  }
  const auto steps = static_cast<long>(std::ceil(horizon / limits.sample_period));
  double worst = std::numeric_limits<double>::infinity();  // smallest normalised margin
  kin::JointVector q;
  kin::VelocityMap J;
  kin::ActuationJacobianT GT;
  for (long k = 0; k <= steps; ++k) {
    const double t = std::min(horizon, static_cast<double>(k) * limits.sample_period);
    const TrajectorySample s = trajectory.sample(t);
    if (!s.p.allFinite() || !s.v.allFinite() || !s.a.allFinite()) {
      check.reason = where(t, s.p) + "the reference is not finite";
      check.worst_time = t;
      check.worst_point = s.p;
      return check;
    }
    for (int i = 0; i < g.num_chains; ++i) {
      double th = 0.0;
      double ph = 0.0;
      if (kin::chainInverse(g, i, s.p, g.branch[i], th, ph) != kin::Status::kOk) {
        check.reason = where(t, s.p) + "chain " + std::to_string(i + 1) + " cannot reach the point";
        check.worst_time = t;
        check.worst_point = s.p;
        return check;
      }
    }
    kin::inverseKinematics(g, s.p, g.branch, q);
    for (int i = 0; i < g.num_chains; ++i) {
      const double margin = std::fabs(std::sin(q(g.phi(i)) - q(g.theta(i))));
      check.min_chain_margin = std::min(check.min_chain_margin, margin);
      if (margin < limits.chain_margin) {
        check.reason = where(t, s.p) + "chain " + std::to_string(i + 1) +
                       " is too close to its singularity (|sin(phi" + std::to_string(i + 1) +
                       " - theta" + std::to_string(i + 1) +
                       ")| = " + belowLimit(margin, limits.chain_margin, "") + ")";
        check.worst_time = t;
        check.worst_point = s.p;
        return check;
      }
      if (margin / limits.chain_margin < worst) {
        worst = margin / limits.chain_margin;
        check.worst_time = t;
        check.worst_point = s.p;
      }
    }
    kin::velocityMap(g, q, J);
    kin::actuationJacobianT(g, J, GT);
    const sing::SingularValues2 sv = sing::singularValues(GT);
    check.min_singular_value = std::min(check.min_singular_value, sv.min);
    check.max_condition = std::max(check.max_condition, sv.condition());
    if (!(sv.min >= limits.min_singular_value)) {
      check.reason = where(t, s.p) +
                     "the actuation is too close to a singularity (sigma_min(G^T) = " +
                     belowLimit(sv.min, limits.min_singular_value, " rad/m") + ")";
      check.worst_time = t;
      check.worst_point = s.p;
      return check;
    }
    if (sv.min / limits.min_singular_value < worst) {
      worst = sv.min / limits.min_singular_value;
      check.worst_time = t;
      check.worst_point = s.p;
    }
  }
  check.worst_point = trajectory.sample(check.worst_time).p;
  check.ok = true;
  return check;
}

}  // namespace pkm::ctl
