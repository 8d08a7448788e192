// The supervisor and controller cores on the four-chain variant (deploy/config/four-chain.yaml,
// d = 2) with one and with two drives lost: the remaining three are still redundant, the
// remaining two exactly actuate the mechanism (paper Example 2) except near their singular
// curve. sigma_min(G^T) and the forces are computed here with libs/kinematics, independently
// of the cores.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/SVD>

#include "controller_core.hpp"
#include "core_fixtures.hpp"
#include "n_chain_rig.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "supervisor_core.hpp"

namespace pkm::svc {
namespace {

using test::estimateAt;
using test::kAllAlive;

const Eigen::Vector2d kHome(0.30, 0.0);  // the gateway's start point

model::Mechanism fourChain() {
  return model::loadMechanism(PKM_FOUR_CHAIN_CONFIG);
}

kin::ActuationJacobianT gtAt(const kin::Geometry& g, const Eigen::Vector2d& X) {
  kin::JointVector q;
  EXPECT_EQ(kin::inverseKinematics(g, X, g.branch, q), kin::Status::kOk);
  kin::VelocityMap J;
  EXPECT_EQ(kin::velocityMap(g, q, J), kin::Status::kOk);
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g, J, GT);
  return GT;
}

// sigma_min of G^T of the actuation `joints` at X (rad/m).
double sigmaMin(const kin::Geometry& g, const std::vector<int>& joints, const Eigen::Vector2d& X) {
  const Eigen::MatrixXd GT = gtAt(g.withActuated(joints), X);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(GT).singularValues()(1);
}

// Every subset of {0, 1, 2, 3} with two or three drives, in order.
std::vector<std::vector<int>> degradedSets() {
  std::vector<std::vector<int>> out;
  for (int mask = 1; mask < 15; ++mask) {
    std::vector<int> s;
    for (int j = 0; j < 4; ++j) {
      if (mask & (1 << j)) s.push_back(j);
    }
    if (s.size() >= 2) out.push_back(s);
  }
  return out;
}

// ---- supervisor ------------------------------------------------------------------------------

class FourChainSupervisor : public ::testing::Test {
 protected:
  FourChainSupervisor() : m(fourChain()), g(kin::Geometry::fromMechanism(m)), core(m, cfg, {}) {}
  void bringUpAt(const Eigen::Vector2d& X) {
    ASSERT_EQ(core.onEstimate(estimateAt(g, X), kAllAlive), SupervisorStatus::kOk);
    ASSERT_EQ(core.mode(), Mode::kReady) << core.reason();
  }
  model::Mechanism m;
  kin::Geometry g;
  SupervisorConfig cfg;
  SupervisorCore core;
};

TEST_F(FourChainSupervisor, OneAndTwoDrivesLostAreDegradedAThirdIsAnEstop) {
  bringUpAt(kHome);
  EXPECT_NEAR(core.sigmaMin(), sigmaMin(g, {0, 1, 2, 3}, kHome), 1e-9);
  core.onOperator(OperatorAction::kMarkFaulted, 2, kAllAlive);  // theta3
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1, 3}));
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_NEAR(core.sigmaMin(), sigmaMin(g, {0, 1, 3}, kHome), 1e-9);
  core.onOperator(OperatorAction::kMarkFaulted, 0, kAllAlive);  // theta1: theta2, theta4 left
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  EXPECT_EQ(core.reason(), "operator marked theta1 faulted: degraded mode on the remaining drives");
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{1, 3}));
  EXPECT_EQ(core.activeGeometry().num_actuated, 2);
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();  // 3.29 rad/m: well conditioned
  EXPECT_NEAR(core.sigmaMin(), sigmaMin(g, {1, 3}, kHome), 1e-9);
  EXPECT_GT(core.sigmaMin(), 2.0 * cfg.sigma_hold);
  // The demo circle stays clear of the pair's singular curve (min 2.1 rad/m): accepted.
  TrajectoryRequest circle;
  circle.id = 9;
  circle.kind = TrajectoryKind::kCircle;
  circle.centre = kHome;
  circle.radius = 0.08;
  circle.frequency = 1.0;
  circle.duration = 2.0;
  core.onTrajectory(circle);
  EXPECT_EQ(core.acceptedTrajectory(), 9u) << core.reason();
  // A third drive: one left, ESTOP.
  core.onOperator(OperatorAction::kMarkFaulted, 1, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "operator marked theta2 faulted: fewer than 2 drives left");
  // Back to two: a reset leaves ESTOP for DEGRADED on them.
  core.onOperator(OperatorAction::kClearFaulted, 1, kAllAlive);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{1, 3}));
}

TEST_F(FourChainSupervisor, TwoDrivesLeftNearTheirSingularCurveHold) {
  // theta3, theta4 alone: their singular curve runs near the start point (0.41 rad/m there,
  // computed here), while all four drives, and any three, are well conditioned at it.
  ASSERT_LT(sigmaMin(g, {2, 3}, kHome), cfg.sigma_hold);
  for (const auto& s : degradedSets()) {
    if (s.size() == 3) {
      EXPECT_GT(sigmaMin(g, s, kHome), cfg.sigma_warn);
    }
  }
  bringUpAt(kHome);
  core.onOperator(OperatorAction::kMarkFaulted, 0, kAllAlive);
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  core.onOperator(OperatorAction::kMarkFaulted, 1, kAllAlive);
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{2, 3}));
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  EXPECT_NEAR(core.sigmaMin(), sigmaMin(g, {2, 3}, kHome), 1e-9);
  EXPECT_NE(core.reason().find("below the hold threshold 1"), std::string::npos) << core.reason();
  // Any trajectory is refused in HOLD; theta2 back: three drives, a reset, DEGRADED again.
  core.onOperator(OperatorAction::kClearFaulted, 1, kAllAlive);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{1, 2, 3}));
}

// ---- controller ------------------------------------------------------------------------------

ControllerEstimate at(const Eigen::Vector2d& X, std::uint64_t cycle) {
  return {true, X, Eigen::Vector2d::Zero(), cycle, static_cast<long long>(cycle) * 1'000'000};
}

SupervisorSample sup(Mode mode, std::span<const int> joints) {
  return {mode, 0, joints};
}

class FourChainController : public ::testing::TestWithParam<ctl::ControllerKind> {};

// Every set down to a pair is built at configure time; in each, the lost drives get exactly
// zero and the force of the remaining ones, F = G tau (eq. 1, virtual work) with libs/kinematics'
// G^T of that set, pulls back towards the hold point.
TEST_P(FourChainController, EveryDegradedSetDownToAPairDistributesOverItsDrives) {
  const model::Mechanism m = fourChain();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ControllerCore core(m, GetParam(), ctl::loadControllerConfig(PKM_FOUR_CHAIN_CONFIG, m));
  std::uint64_t cycle = 0;
  kin::ActuatorVector tau;
  core.onSupervisor(sup(Mode::kReady, {}));
  ASSERT_TRUE(core.accept(at(kHome, ++cycle)));
  core.cycle(at(kHome, cycle), tau);  // the hold point: home
  const Eigen::Vector2d d(0.004, -0.003);
  for (const auto& set : degradedSets()) {
    ASSERT_EQ(core.onSupervisor(sup(Mode::kDegraded, set)), SupervisorUpdate::kActuationChanged);
    EXPECT_EQ(core.activeJoints(), set);
    ASSERT_TRUE(core.accept(at(kHome + d, ++cycle)));
    const ControllerCycle c = core.cycle(at(kHome + d, cycle), tau);
    ASSERT_TRUE(ctl::producedTorque(c.status)) << ctl::toString(c.status);
    ASSERT_EQ(tau.size(), 4);
    kin::ActuatorVector tau_set(static_cast<Eigen::Index>(set.size()));
    for (int j = 0, k = 0; j < 4; ++j) {
      if (std::find(set.begin(), set.end(), j) == set.end()) {
        EXPECT_EQ(tau(j), 0.0) << "lost drive " << j;
      } else {
        tau_set(k++) = tau(j);
      }
    }
    const Eigen::Vector2d F = gtAt(g.withActuated(set), kHome + d).transpose() * tau_set;
    EXPECT_LT(F.dot(d), 0.0) << ctl::toString(GetParam()) << " set of " << set.size();
  }
}

INSTANTIATE_TEST_SUITE_P(AllControllers, FourChainController,
                         ::testing::Values(ctl::ControllerKind::kKinematic,
                                           ctl::ControllerKind::kJointPd,
                                           ctl::ControllerKind::kComputedTorque),
                         test::kindName);

// Two drives left near their singular curve (theta3, theta4; det G^T = 0 found here by
// bisection with libs/kinematics): the torque a 2 mm error asks for grows as sigma_min falls
// until the drive limits saturate it (the motion torque scaled down), the limits are never
// exceeded, and on the curve itself there is no torque at all (G G^T singular: no force can be
// distributed). The supervisor holds long before (sigma_min < 1 rad/m).
TEST(FourChainControllerNearTheCurve, TwoDrivesLeftSaturateNearTheirSingularCurveAndStopOnIt) {
  const model::Mechanism m = fourChain();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  const kin::Geometry g34 = g.withActuated(std::vector<int>{2, 3});
  // The curve between home (0.41 rad/m) and the nearest point of the other sign of det G^T.
  Eigen::Vector2d a = kHome, b = kHome;
  double da = test::det2(g34, a);
  bool found = false;
  for (double r = 0.005; r < 0.1 && !found; r += 0.005) {
    for (int k = 0; k < 72 && !found; ++k) {
      b = kHome + r * Eigen::Vector2d(std::cos(k * 0.0872665), std::sin(k * 0.0872665));
      found = test::det2(g34, b) * da < 0.0 && test::chainMargin(g, b) > 0.1;
    }
  }
  ASSERT_TRUE(found) << "no singular curve of theta3, theta4 near the start";
  for (int i = 0; i < 80; ++i) {
    const Eigen::Vector2d mid = 0.5 * (a + b);
    const double dm = test::det2(g34, mid);
    if (dm * da > 0.0) {
      a = mid;
      da = dm;
    } else {
      b = mid;
    }
  }
  const Eigen::Vector2d S = 0.5 * (a + b);
  const Eigen::Vector2d off = (kHome - S).normalized();
  const std::vector<int> pair{2, 3};
  kin::ActuatorVector tau;
  double previous = 0.0;
  for (double dist : {5e-2, 2e-2, 5e-3, 1e-3, 1e-4, 0.0}) {
    const Eigen::Vector2d X = S + dist * off;
    // A fresh hold point 2 mm from X: the same correction asked at every distance.
    ControllerCore c(m, ctl::ControllerKind::kComputedTorque,
                     ctl::loadControllerConfig(PKM_FOUR_CHAIN_CONFIG, m));
    c.onSupervisor(sup(Mode::kDegraded, pair));
    ASSERT_TRUE(c.accept(at(X + Eigen::Vector2d(0.002, 0.0), 1)));
    c.cycle(at(X + Eigen::Vector2d(0.002, 0.0), 1), tau);  // the hold point
    ASSERT_TRUE(c.accept(at(X, 2)));
    const ControllerCycle out = c.cycle(at(X, 2), tau);
    const double sigma = dist > 0.0 ? sigmaMin(g, pair, X) : 0.0;
    std::printf(
        "theta3,theta4 at %.0e m from the curve: sigma_min %.3g rad/m, %s, |tau| %.3g N m\n", dist,
        sigma, ctl::toString(out.status), tau.norm());
    for (int k = 0; k < 4; ++k) EXPECT_LE(std::fabs(tau(k)), 5.0 + 1e-9) << dist;
    EXPECT_EQ(tau(0), 0.0);
    EXPECT_EQ(tau(1), 0.0);
    if (dist > 0.0) {
      EXPECT_TRUE(ctl::producedTorque(out.status)) << ctl::toString(out.status);
      EXPECT_GE(tau.norm(), previous - 1e-9) << dist;  // growing towards the curve
      previous = tau.norm();
    }
    if (dist > 0.0 && dist <= 1e-3) {
      EXPECT_EQ(out.status, ctl::Status::kSaturated) << ctl::toString(out.status);
    }
    if (dist == 0.0) {
      EXPECT_TRUE(out.no_torque) << ctl::toString(out.status);
      EXPECT_EQ(out.status, ctl::Status::kSingular) << ctl::toString(out.status);
      EXPECT_TRUE(tau.isZero(0.0));
    }
  }
}

// A preload vector of the full set (four entries) builds every degraded set (it threw for the
// sets with a drive lost: "the preload vector has 4 entries for 3 actuators"); at rest, three
// drives keep a preload in their null(G) (no force, F = G tau = 0) and a pair has none.
TEST(FourChainControllerPreload, ThePreloadVectorIsRestrictedToTheRemainingDrives) {
  const model::Mechanism m = fourChain();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ctl::ControllerConfig cfg = ctl::loadControllerConfig(PKM_FOUR_CHAIN_CONFIG, m);
  cfg.preload.v.resize(4);
  cfg.preload.v << 0.3, -0.2, 0.25, -0.3;
  std::unique_ptr<ControllerCore> core;
  ASSERT_NO_THROW(
      core = std::make_unique<ControllerCore>(m, ctl::ControllerKind::kComputedTorque, cfg));
  kin::ActuatorVector tau;
  std::uint64_t cycle = 0;
  for (const auto& set : std::vector<std::vector<int>>{{0, 1, 3}, {1, 3}}) {
    core->onSupervisor(sup(Mode::kDegraded, set));
    ASSERT_TRUE(core->accept(at(kHome, ++cycle)));
    ASSERT_TRUE(ctl::producedTorque(core->cycle(at(kHome, cycle), tau).status));
    kin::ActuatorVector tau_set(static_cast<Eigen::Index>(set.size()));
    for (std::size_t k = 0; k < set.size(); ++k)
      tau_set(static_cast<Eigen::Index>(k)) = tau(set[k]);
    const Eigen::Vector2d F = gtAt(g.withActuated(set), kHome).transpose() * tau_set;
    EXPECT_LT(F.norm(), 1e-9) << set.size();
    if (set.size() == 3) {
      EXPECT_GT(tau_set.norm(), 0.05);
    } else {
      EXPECT_LT(tau_set.norm(), 1e-9);
    }
  }
}

// Six drives: the sets with one or two lost are built; a set with three lost is not, and the
// controller then commands no torque instead of distributing over drives that are gone.
TEST(SixChainController, ASetThatWasNotBuiltCommandsNoTorque) {
  const model::Mechanism m = test::evenChains(6);
  ControllerCore core(m, ctl::ControllerKind::kComputedTorque, ctl::ControllerConfig{});
  kin::ActuatorVector tau;
  const Eigen::Vector2d home(0.30, 0.0);
  const std::vector<int> four{0, 2, 3, 5}, three{0, 2, 4};
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, four)), SupervisorUpdate::kActuationChanged);
  ASSERT_TRUE(core.accept(at(home, 1)));
  ControllerCycle c = core.cycle(at(home + Eigen::Vector2d(0.003, 0.0), 1), tau);
  EXPECT_TRUE(ctl::producedTorque(c.status)) << ctl::toString(c.status);
  EXPECT_FALSE(c.no_torque);
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, three)), SupervisorUpdate::kActuationChanged);
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, three)), SupervisorUpdate::kOk);  // once
  ASSERT_TRUE(core.accept(at(home, 2)));
  c = core.cycle(at(home + Eigen::Vector2d(0.003, 0.0), 2), tau);
  EXPECT_TRUE(c.no_torque);
  EXPECT_EQ(tau.size(), 6);
  EXPECT_TRUE(tau.isZero(0.0));
  // Back to a built set: torque again.
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, four)), SupervisorUpdate::kActuationChanged);
  ASSERT_TRUE(core.accept(at(home, 3)));
  c = core.cycle(at(home + Eigen::Vector2d(0.003, 0.0), 3), tau);
  EXPECT_FALSE(c.no_torque);
}

}  // namespace
}  // namespace pkm::svc
