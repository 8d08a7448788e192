#pragma once
// Shared inputs of the service-core tests (services/common/*_core.hpp): the rig, end-effector
// estimates at a point, encoder readings, and points found with the kinematics library alone
// (independently of the cores): where a chain is nearly stretched, and where the actuation
// theta1, theta3 (theta2 lost) is singular.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pkm/control/controller_config.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "supervisor_core.hpp"
#include "test_rig.hpp"

namespace pkm::test {

inline constexpr svc::PeerLiveness kAllAlive{true, true, true};

/// Test names for the controller kinds ("kinematic", "pd", "computedtorque").
inline std::string kindName(const ::testing::TestParamInfo<ctl::ControllerKind>& info) {
  std::string n = ctl::toString(info.param);
  std::erase(n, '-');
  return n;
}

/// Theta on the rig's branch at X (the whole manifold point), for the supervisor.
inline svc::EstimateSample estimateAt(const kin::Geometry& g, const Eigen::Vector2d& X,
                                      double residual = 0.0, long long time_ns = 0) {
  svc::EstimateSample e;
  e.valid = kin::inverseKinematics(g, X, g.branch, e.theta) == kin::Status::kOk;
  e.X = X;
  e.residual = residual;
  e.time_ns = time_ns;
  return e;
}

/// The actuated encoder angles at X.
inline kin::ActuatorVector encodersAt(const kin::Geometry& g, const Eigen::Vector2d& X) {
  kin::JointVector q;
  kin::inverseKinematics(g, X, g.branch, q);
  kin::ActuatorVector qa;
  kin::selectActuated(g, q, qa);
  return qa;
}

/// min_i |sin(phi_i - theta_i)| at X (the chains' distance from stretched or folded).
inline double chainMargin(const kin::Geometry& g, const Eigen::Vector2d& X) {
  kin::JointVector q;
  if (kin::inverseKinematics(g, X, g.branch, q) != kin::Status::kOk) return 0.0;
  double m = 1.0;
  for (int c = 0; c < g.num_chains; ++c) {
    m = std::min(m, std::fabs(std::sin(q(g.phi(c)) - q(g.theta(c)))));
  }
  return m;
}

/// det G^T of an actuation of two joints at X (NaN where not reachable).
inline double det2(const kin::Geometry& g2, const Eigen::Vector2d& X) {
  kin::JointVector q;
  if (kin::inverseKinematics(g2, X, g2.branch, q) != kin::Status::kOk) return std::nan("");
  kin::VelocityMap J;
  if (kin::velocityMap(g2, q, J) != kin::Status::kOk) return std::nan("");
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g2, J, GT);
  return GT(0, 0) * GT(1, 1) - GT(0, 1) * GT(1, 0);
}

/// A point on the singular curve of theta1, theta3 near start (bisection on det G^T along
/// the first ray that crosses it); start itself when there is none.
inline Eigen::Vector2d singularPointOf13(const kin::Geometry& g3, const Eigen::Vector2d& start) {
  const kin::Geometry g13 = g3.withActuated(std::vector<int>{0, 2});
  for (double r = 0.03; r <= 0.12; r += 0.01) {
    for (int k = 0; k < 36; ++k) {
      Eigen::Vector2d a = start;
      Eigen::Vector2d b = start + r * Eigen::Vector2d(std::cos(k * 0.1745), std::sin(k * 0.1745));
      double da = det2(g13, a);
      const double db = det2(g13, b);
      if (!(std::isfinite(da) && std::isfinite(db) && da * db < 0)) continue;
      for (int i = 0; i < 60; ++i) {
        const Eigen::Vector2d mid = 0.5 * (a + b);
        const double dm = det2(g13, mid);
        if (dm * da > 0) {
          a = mid;
          da = dm;
        } else {
          b = mid;
        }
      }
      return 0.5 * (a + b);
    }
  }
  return start;
}

/// A reachable point where some chain is nearly stretched: bisection along +x from start to
/// the edge of the workspace.
inline Eigen::Vector2d nearWorkspaceEdge(const kin::Geometry& g, const Eigen::Vector2d& start) {
  kin::JointVector q;
  Eigen::Vector2d in = start, out = start + Eigen::Vector2d(1.0, 0.0);
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector2d mid = 0.5 * (in + out);
    (kin::inverseKinematics(g, mid, g.branch, q) == kin::Status::kOk ? in : out) = mid;
  }
  return in;
}

}  // namespace pkm::test
