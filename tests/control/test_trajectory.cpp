// Trajectories: velocity and acceleration against central finite differences of the
// position, the boundary conditions each kind promises, and the spline's exactness on a
// cubic; the workspace / singularity admission check on the rig.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <regex>
#include <string>
#include <utility>

#include "pkm/control/trajectory.hpp"
#include "pkm/control/trajectory_check.hpp"
#include "test_rig.hpp"

namespace pkm::ctl {
namespace {

// Max deviation of v and a from central differences of p (and of v) over [t0, t1].
void expectConsistentDerivatives(const Trajectory& tr, double t0, double t1, double tol_v,
                                 double tol_a) {
  const double h = 1e-5;
  // Interior samples only: at the ends the reference holds, so differences are one-sided.
  for (int k = 1; k < 400; ++k) {
    const double t = t0 + (t1 - t0) * k / 400.0;
    const TrajectorySample s = tr.sample(t);
    const TrajectorySample sp = tr.sample(t + h);
    const TrajectorySample sm = tr.sample(t - h);
    const Eigen::Vector2d v_fd = (sp.p - sm.p) / (2.0 * h);
    const Eigen::Vector2d a_fd = (sp.v - sm.v) / (2.0 * h);
    EXPECT_LT((s.v - v_fd).norm(), tol_v) << tr.kind() << " at t = " << t;
    EXPECT_LT((s.a - a_fd).norm(), tol_a) << tr.kind() << " at t = " << t;
  }
}

TEST(Trajectory, HoldIsAtRest) {
  const Trajectory tr = HoldTrajectory({0.3, 0.01});
  const TrajectorySample s = tr.sample(12.0);
  EXPECT_EQ(s.p, Eigen::Vector2d(0.3, 0.01));
  EXPECT_EQ(s.v.norm(), 0.0);
  EXPECT_EQ(s.a.norm(), 0.0);
  EXPECT_EQ(tr.kind(), "hold");
}

TEST(Trajectory, PointToPointIsMinimumJerk) {
  const Eigen::Vector2d p0(0.25, -0.05), p1(0.35, 0.06);
  const double T = 0.8;
  const Trajectory tr = PointToPointTrajectory(p0, p1, T);
  // Ends at rest with zero acceleration.
  for (double t : {0.0, T}) {
    const TrajectorySample s = tr.sample(t);
    EXPECT_LT(s.v.norm(), 1e-15);
    EXPECT_LT(s.a.norm(), 1e-12);
  }
  EXPECT_LT((tr.sample(0.0).p - p0).norm(), 1e-15);
  EXPECT_LT((tr.sample(T).p - p1).norm(), 1e-15);
  // Minimum-jerk profile: half-way at T/2 with the peak speed 15/8 |p1 - p0| / T.
  const TrajectorySample mid = tr.sample(T / 2);
  EXPECT_LT((mid.p - 0.5 * (p0 + p1)).norm(), 1e-15);
  EXPECT_NEAR(mid.v.norm(), 15.0 / 8.0 * (p1 - p0).norm() / T, 1e-12);
  // Straight line: the velocity is parallel to p1 - p0 everywhere.
  const Eigen::Vector2d d = (p1 - p0).normalized();
  for (double t = 0.0; t < T; t += 0.05) {
    const Eigen::Vector2d v = tr.sample(t).v;
    EXPECT_LT(std::fabs(v.x() * d.y() - v.y() * d.x()), 1e-14);
  }
  expectConsistentDerivatives(tr, 0.0, T, 1e-8, 1e-6);
  EXPECT_THROW(PointToPointTrajectory(p0, p1, 0.0), std::invalid_argument);
}

TEST(Trajectory, CircleRampsInWithoutAVelocityStep) {
  CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.08;
  p.frequency = 2.0;
  p.ramp_time = 0.5;
  p.duration = 3.0;
  const Trajectory tr = CircleTrajectory(p);
  // Starts at rest on the circle at the start angle, with zero acceleration.
  const TrajectorySample s0 = tr.sample(0.0);
  EXPECT_LT((s0.p - Eigen::Vector2d(0.38, 0.0)).norm(), 1e-15);
  EXPECT_EQ(s0.v.norm(), 0.0);
  EXPECT_EQ(s0.a.norm(), 0.0);
  const TrajectorySample s_early = tr.sample(1e-3);
  EXPECT_LT(s_early.v.norm(), 1e-6);  // ~ t^3
  // Stays on the circle; after the ramp, speed = 2 pi f r and centripetal acceleration v^2/r.
  for (double t = 0.0; t <= 3.2; t += 0.01) {
    EXPECT_NEAR((tr.sample(t).p - p.centre).norm(), p.radius, 1e-14);
  }
  const double v = 2.0 * std::numbers::pi * p.frequency * p.radius;
  for (double t = 0.6; t < 2.5; t += 0.1) {
    const TrajectorySample s = tr.sample(t);
    EXPECT_NEAR(s.v.norm(), v, 1e-12);
    EXPECT_NEAR(s.a.norm(), v * v / p.radius, 1e-10);
    EXPECT_NEAR(s.v.dot(s.p - p.centre), 0.0, 1e-12);
  }
  // Ramp-out: at rest from the duration on.
  const TrajectorySample s_end = tr.sample(3.0);
  EXPECT_LT(s_end.v.norm(), 1e-12);
  EXPECT_LT(s_end.a.norm(), 1e-9);
  EXPECT_EQ(tr.sample(5.0).p, s_end.p);
  // The phase after the ramp-in lags a constant-rate start by half the ramp time.
  const TrajectorySample s1 = tr.sample(1.0);
  const double angle = std::atan2(s1.p.y(), s1.p.x() - 0.30);
  const double expected = kin::wrapAngle(2.0 * std::numbers::pi * 2.0 * (1.0 - 0.25));
  EXPECT_NEAR(kin::wrapAngle(angle - expected), 0.0, 1e-12);
  expectConsistentDerivatives(tr, 0.0, 3.2, 1e-7, 1e-4);
  // Continuity of velocity and acceleration at the ramp boundaries.
  for (double tb : {0.5, 2.5}) {
    EXPECT_LT((tr.sample(tb - 1e-9).v - tr.sample(tb + 1e-9).v).norm(), 1e-7);
    EXPECT_LT((tr.sample(tb - 1e-9).a - tr.sample(tb + 1e-9).a).norm(), 1e-5);
  }
  p.duration = 0.9;
  EXPECT_THROW(CircleTrajectory{p}, std::invalid_argument);
}

TEST(Trajectory, SplineReproducesACubicWithZeroEndSlopes) {
  // p(t) = 3t^2 - 2t^3 has p'(0) = p'(1) = 0: the clamped spline through any samples of it
  // is p itself.
  auto f = [](double t) { return 3 * t * t - 2 * t * t * t; };
  auto fd = [](double t) { return 6 * t - 6 * t * t; };
  auto fdd = [](double t) { return 6 - 12 * t; };
  const std::vector<double> times{0.0, 0.2, 0.45, 0.7, 1.0};
  std::vector<Eigen::Vector2d> pts;
  for (double t : times) pts.emplace_back(0.3 + 0.1 * f(t), -0.05 * f(t));
  const Trajectory tr = SplineTrajectory(times, pts);
  for (double t = 0.0; t <= 1.0; t += 0.01) {
    const TrajectorySample s = tr.sample(t);
    EXPECT_NEAR(s.p.x(), 0.3 + 0.1 * f(t), 1e-14);
    EXPECT_NEAR(s.v.x(), 0.1 * fd(t), 1e-13);
    EXPECT_NEAR(s.a.x(), 0.1 * fdd(t), 1e-11);
    EXPECT_NEAR(s.a.y(), -0.05 * fdd(t), 1e-11);
  }
}

TEST(Trajectory, SplineInterpolatesWithContinuousAcceleration) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const std::vector<double> times{0.0, 0.3, 0.5, 1.1, 1.4, 2.0};
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t k = 0; k < times.size(); ++k) pts.emplace_back(0.3 + u(rng), u(rng));
  const Trajectory tr = SplineTrajectory(times, pts);
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_LT((tr.sample(times[k]).p - pts[k]).norm(), 1e-14);
  }
  EXPECT_LT(tr.sample(0.0).v.norm(), 1e-15);
  EXPECT_LT(tr.sample(2.0).v.norm(), 1e-15);
  for (std::size_t k = 1; k + 1 < times.size(); ++k) {
    const double t = times[k];
    EXPECT_LT((tr.sample(t - 1e-10).v - tr.sample(t + 1e-10).v).norm(), 1e-8);
    EXPECT_LT((tr.sample(t - 1e-10).a - tr.sample(t + 1e-10).a).norm(), 1e-6);
  }
  expectConsistentDerivatives(tr, 0.0, 2.0, 1e-7, 1e-3);  // jerk steps at the knots
  EXPECT_THROW(SplineTrajectory({0.0, 0.0}, {pts[0], pts[1]}), std::invalid_argument);
  EXPECT_THROW(SplineTrajectory({0.0}, {pts[0]}), std::invalid_argument);
}

TEST(TrajectoryCheck, DemoCircleIsAccepted) {
  const kin::Geometry g = test::rigGeometry();
  CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.08;
  p.frequency = 1.0;
  const TrajectoryCheck c = checkTrajectory(g, CircleTrajectory(p));
  EXPECT_TRUE(c.ok) << c.reason;
  // hkust-rig.md: condition number of G^T <= 4 along this circle.
  EXPECT_LE(c.max_condition, 4.0);
  EXPECT_GT(c.min_singular_value, 1.0);
}

TEST(TrajectoryCheck, UnreachablePointIsRejectedWithItsChain) {
  const kin::Geometry g = test::rigGeometry();
  // Chain 2 (base (0.46, -0.155)) reaches at most l1 + l2 = 0.475 m; (-0.3, 0) is 0.776 m away.
  const TrajectoryCheck c = checkTrajectory(g, HoldTrajectory({-0.30, 0.0}));
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("chain 2 cannot reach"), std::string::npos) << c.reason;
}

TEST(TrajectoryCheck, PathThroughTheUmbrellaPointIsRejected) {
  // Paper Example 3: the Whitney umbrella of the three-actuator rig on branch (-1,-1,-1)
  // (reference X = (0.11236, 0.14961) m), where sigma_min(G^T) ~ 1e-16.
  const kin::Geometry g = test::rigGeometry().withBranch(kin::parseBranch("-1,-1,-1", 3));
  const Eigen::Vector2d umbrella(0.11236, 0.14961);
  TrajectoryLimits lim;
  lim.min_singular_value = 0.3;
  // Through the umbrella point from the inside of this branch's workspace (which ends about
  // 0.02 m to the left of it).
  const TrajectoryCheck c =
      checkTrajectory(g,
                      PointToPointTrajectory(umbrella + Eigen::Vector2d(0.04, 0.0),
                                             umbrella - Eigen::Vector2d(0.005, 0.0), 1.0),
                      lim);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("sigma_min(G^T)"), std::string::npos) << c.reason;
  EXPECT_LT((c.worst_point - umbrella).norm(), 0.01) << c.reason;
  // The same path stopping 0.03 m short of the point passes.
  EXPECT_TRUE(checkTrajectory(g,
                              PointToPointTrajectory(umbrella + Eigen::Vector2d(0.04, 0.0),
                                                     umbrella + Eigen::Vector2d(0.03, 0.0), 1.0),
                              lim)
                  .ok);
}

// The numbers of "= V rad/m < L rad/m" in a rejection reason (NaN when the reason has none).
std::pair<double, double> comparedNumbers(const std::string& reason, const std::string& unit) {
  const std::regex re("= ([-+0-9.eE]+)" + unit + " < ([-+0-9.eE]+)" + unit + "\\)");
  std::smatch m;
  if (!std::regex_search(reason, m, re)) return {std::nan(""), std::nan("")};
  return {std::stod(m[1].str()), std::stod(m[2].str())};
}

TEST(TrajectoryCheck, RejectionJustBelowTheLimitReadsTrue) {
  // A threshold a hair above the demo circle's smallest sigma_min(G^T): rounded to 3 digits,
  // both sides used to print as the same number, a comparison that read false.
  const kin::Geometry g = test::rigGeometry();
  CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.08;
  p.frequency = 1.0;
  const double sigma = checkTrajectory(g, CircleTrajectory(p)).min_singular_value;
  for (const double rel : {1e-4, 1e-7, 1e-12}) {
    TrajectoryLimits lim;
    lim.min_singular_value = sigma * (1.0 + rel);
    const TrajectoryCheck c = checkTrajectory(g, CircleTrajectory(p), lim);
    ASSERT_FALSE(c.ok);
    const auto [v, l] = comparedNumbers(c.reason, " rad/m");
    EXPECT_LT(v, l) << c.reason;
    // Each side still the value it stands for, to 3 significant digits at least.
    EXPECT_NEAR(v, sigma, 5e-3 * sigma) << c.reason;
    EXPECT_NEAR(l, lim.min_singular_value, 5e-3 * lim.min_singular_value) << c.reason;
  }
  // Far apart, three digits as before.
  TrajectoryLimits lim;
  lim.min_singular_value = 10.0 * sigma;
  const TrajectoryCheck c = checkTrajectory(g, CircleTrajectory(p), lim);
  char expected[64];
  std::snprintf(expected, sizeof expected, " < %.3g rad/m)", 10.0 * sigma);
  EXPECT_NE(c.reason.find(expected), std::string::npos) << c.reason;
}

TEST(TrajectoryCheck, ChainMarginIsEnforced) {
  const kin::Geometry g = test::rigGeometry();
  // Towards chain 1's full stretch (|X - A1| -> l1 + l2 = 0.475 m).
  const TrajectoryCheck c =
      checkTrajectory(g, PointToPointTrajectory({0.30, 0.0}, {0.4749, 0.0}, 1.0));
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("too close to its singularity"), std::string::npos) << c.reason;
  const auto [v, l] = comparedNumbers(c.reason, "");
  EXPECT_LT(v, l) << c.reason;
}

}  // namespace
}  // namespace pkm::ctl
