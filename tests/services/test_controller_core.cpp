// ControllerCore in-process (libs/stack/controller_core.hpp): it obeys the supervisor's
// modes, runs only the accepted trajectory, switches actuation in degraded mode, and runs every
// controller kind (ctl::ControlStep), including joint PD.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "controller_core.hpp"
#include "core_fixtures.hpp"
#include "pkm/control/controller_config_loader.hpp"

namespace pkm::svc {
namespace {

const Eigen::Vector2d kHome(0.30, 0.0);

ControllerEstimate at(const Eigen::Vector2d& X, std::uint64_t cycle,
                      const Eigen::Vector2d& X_dot = Eigen::Vector2d::Zero()) {
  return {true, X, X_dot, cycle, static_cast<long long>(cycle) * 1'000'000};
}

SupervisorSample sup(Mode mode, std::uint32_t accepted = 0,
                     std::span<const int> joints = std::span<const int>()) {
  return {mode, accepted, joints};
}

// The end-effector force of the drive torques, F = G tau (virtual work with eq. 1); the
// preload in null(G) adds none.
Eigen::Vector2d forceOf(const kin::Geometry& g, const Eigen::Vector2d& X,
                        const kin::ActuatorVector& tau) {
  kin::JointVector q;
  EXPECT_EQ(kin::inverseKinematics(g, X, g.branch, q), kin::Status::kOk);
  kin::VelocityMap J;
  kin::velocityMap(g, q, J);
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g, J, GT);
  return GT.transpose() * tau;
}

class ControllerCoreKinds : public ::testing::TestWithParam<ctl::ControllerKind> {};

// Every kind holds the point where it started: displaced by 5 mm, the force points back.
TEST_P(ControllerCoreKinds, HoldsTheStartPointAgainstADisplacement) {
  const model::Mechanism m = test::rig();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ControllerCore core(m, GetParam(), ctl::loadControllerConfig(PKM_RIG_CONFIG, m));
  kin::ActuatorVector tau;
  core.onSupervisor(sup(Mode::kReady));
  ASSERT_TRUE(core.accept(at(kHome, 1)));
  ControllerCycle c = core.cycle(at(kHome, 1), tau);
  EXPECT_TRUE(ctl::producedTorque(c.status)) << ctl::toString(c.status);
  EXPECT_EQ(core.holdPoint(), kHome);
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(0.005, 0.0), Eigen::Vector2d(0.0, -0.005)}) {
    c = core.cycle(at(kHome + d, 2), tau);
    ASSERT_TRUE(ctl::producedTorque(c.status)) << ctl::toString(c.status);
    ASSERT_EQ(tau.size(), 3);
    EXPECT_LT(forceOf(g, kHome + d, tau).dot(d), 0.0) << ctl::toString(GetParam());
    EXPECT_NEAR(core.lastError().norm(), 0.005, 1e-12);
  }
  EXPECT_EQ(core.kind(), GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllControllers, ControllerCoreKinds,
                         ::testing::Values(ctl::ControllerKind::kKinematic,
                                           ctl::ControllerKind::kJointPd,
                                           ctl::ControllerKind::kComputedTorque),
                         test::kindName);

class ControllerCoreTest : public ::testing::Test {
 protected:
  ControllerCoreTest()
      : m(test::rig()),
        g(kin::Geometry::fromMechanism(m)),
        core(m, ctl::ControllerKind::kComputedTorque,
             ctl::loadControllerConfig(PKM_RIG_CONFIG, m)) {}
  ControllerCycle run(const Eigen::Vector2d& X) {
    const ControllerEstimate e = at(X, ++cycle);
    EXPECT_TRUE(core.accept(e));
    return core.cycle(e, tau);
  }
  bool zero() const { return tau.size() == 3 && tau.isZero(0.0); }

  model::Mechanism m;
  kin::Geometry g;
  ControllerCore core;
  kin::ActuatorVector tau;
  std::uint64_t cycle = 0;
};

TEST_F(ControllerCoreTest, ZeroTorqueWithoutASupervisorAndInInitEstopAndFault) {
  EXPECT_TRUE(run(kHome).zero_torque);
  EXPECT_TRUE(zero());
  for (Mode mode : {Mode::kInit, Mode::kEstop, Mode::kFault}) {
    core.onSupervisor(sup(mode));
    EXPECT_TRUE(run(kHome + Eigen::Vector2d(0.01, 0)).zero_torque);
    EXPECT_TRUE(zero()) << modeName(mode);
  }
  for (Mode mode : {Mode::kReady, Mode::kRunning, Mode::kDegraded}) {
    core.onSupervisor(sup(mode));
    EXPECT_FALSE(run(kHome + Eigen::Vector2d(0.01, 0)).zero_torque) << modeName(mode);
    EXPECT_FALSE(zero()) << modeName(mode);
  }
  // HOLD holds where the end-effector is when it comes, and pulls back from there.
  core.onSupervisor(sup(Mode::kHold));
  EXPECT_EQ(core.holdPoint(), kHome + Eigen::Vector2d(0.01, 0));
  EXPECT_FALSE(run(kHome).zero_torque);
  EXPECT_FALSE(zero());
}

TEST_F(ControllerCoreTest, ASilentSupervisorIsAnEstopAndAModeOutOfRangeIsRejected) {
  core.supervisorAlive(false);  // never heard: nothing yet
  EXPECT_EQ(core.mode(), Mode::kInit);
  core.onSupervisor(sup(Mode::kReady));
  core.supervisorAlive(true);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.onSupervisor(sup(static_cast<Mode>(7))), SupervisorUpdate::kRejected);
  EXPECT_EQ(core.mode(), Mode::kReady);
  core.supervisorAlive(false);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_TRUE(run(kHome).zero_torque);
  EXPECT_TRUE(zero());
}

TEST_F(ControllerCoreTest, UnusableOrOldEstimatesAreRejectedAndCounted) {
  EXPECT_TRUE(core.accept(at(kHome, 5)));
  EXPECT_FALSE(core.accept(at(kHome, 5)));  // repeated
  EXPECT_FALSE(core.accept(at(kHome, 4)));  // old
  ControllerEstimate e = at(kHome, 6);
  e.valid = false;
  EXPECT_FALSE(core.accept(e));
  e = at(Eigen::Vector2d(std::nan(""), 0.0), 7);
  EXPECT_FALSE(core.accept(e));
  e = at(kHome, 8, Eigen::Vector2d(0.0, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(core.accept(e));
  EXPECT_TRUE(core.accept(at(kHome, 9)));
  EXPECT_EQ(core.rejectedInputs(), 5u);
}

TEST_F(ControllerCoreTest, DegradedModeDistributesOverTheRemainingDrives) {
  const std::vector<int> d13{0, 2}, unknown{5, 6}, all{0, 1, 2};
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, 0, d13)), SupervisorUpdate::kActuationChanged);
  EXPECT_EQ(core.activeJoints(), d13);
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, 0, d13)), SupervisorUpdate::kOk);
  EXPECT_EQ(core.onSupervisor(sup(Mode::kDegraded, 0, unknown)), SupervisorUpdate::kOk);
  EXPECT_EQ(core.activeJoints(), d13);
  run(kHome);
  const ControllerCycle c = run(kHome + Eigen::Vector2d(0.005, 0.005));
  ASSERT_TRUE(ctl::producedTorque(c.status)) << ctl::toString(c.status);
  EXPECT_EQ(tau(1), 0.0);  // theta2 is lost
  EXPECT_NE(tau(0), 0.0);
  EXPECT_NE(tau(2), 0.0);
  EXPECT_EQ(core.onSupervisor(sup(Mode::kReady, 0, all)), SupervisorUpdate::kActuationChanged);
  run(kHome + Eigen::Vector2d(0.005, 0.005));
  EXPECT_NE(tau(1), 0.0);
}

TEST_F(ControllerCoreTest, RunsOnlyTheAcceptedTrajectoryAndHoldsWhereItIsOnHold) {
  TrajectoryRequest r;
  r.id = 3;
  r.kind = TrajectoryKind::kCircle;
  r.centre = kHome;
  r.radius = 0.05;
  r.frequency = 1.0;
  r.duration = 0.5;
  core.onTrajectory(r);
  core.onSupervisor(sup(Mode::kReady));
  run(kHome);
  EXPECT_EQ(core.trajectoryId(), 0u);  // not accepted yet
  core.onSupervisor(sup(Mode::kRunning, 3));
  run(kHome);
  EXPECT_EQ(core.trajectoryId(), 3u);
  const Eigen::Vector2d here = kHome + Eigen::Vector2d(0.002, 0.001);
  run(here);
  core.onSupervisor(sup(Mode::kHold, 0));
  EXPECT_EQ(core.trajectoryId(), 0u);
  EXPECT_EQ(core.holdPoint(), here);
  run(kHome);
  EXPECT_NEAR((core.lastError() - (here - kHome)).norm(), 0.0, 1e-15);
  // Accepted again (RUNNING): it runs to its end and holds the end point.
  core.onSupervisor(sup(Mode::kRunning, 3));
  run(kHome);
  EXPECT_EQ(core.trajectoryId(), 0u);  // the same id does not restart
  EXPECT_EQ(core.finishedId(), 0u);
}

TEST_F(ControllerCoreTest, ATrajectoryRunsToItsEndAndTheEndIsHeld) {
  TrajectoryRequest r;
  r.id = 4;
  r.kind = TrajectoryKind::kHold;
  r.centre = kHome;
  r.duration = 0.01;  // 10 cycles
  core.onTrajectory(r);
  core.onSupervisor(sup(Mode::kRunning, 4));
  for (int k = 0; k < 9; ++k) run(kHome);
  EXPECT_EQ(core.trajectoryId(), 4u);
  for (int k = 0; k < 3; ++k) run(kHome);
  EXPECT_EQ(core.trajectoryId(), 0u);
  EXPECT_EQ(core.finishedId(), 4u);
  EXPECT_EQ(core.holdPoint(), kHome);
  EXPECT_EQ(core.rmsError(), 0.0);
}

TEST_F(ControllerCoreTest, AMalformedAcceptedTrajectoryIsReportedAndNotRun) {
  TrajectoryRequest r;
  r.id = 8;
  r.kind = TrajectoryKind::kCircle;
  r.centre = kHome;
  r.radius = -1.0;
  core.onTrajectory(r);
  core.onSupervisor(sup(Mode::kRunning, 8));
  EXPECT_TRUE(run(kHome).malformed_plan);
  EXPECT_EQ(core.acceptedId(), 8u);
  EXPECT_EQ(core.trajectoryId(), 0u);
  EXPECT_FALSE(run(kHome).malformed_plan);  // reported once
}

TEST_F(ControllerCoreTest, StatusEveryTenthCycle) {
  core.onSupervisor(sup(Mode::kReady));
  int published = 0;
  for (int k = 0; k < 30; ++k) published += run(kHome).publish_status;
  EXPECT_EQ(published, 3);
  EXPECT_EQ(core.cycles(), 30u);
}

}  // namespace
}  // namespace pkm::svc
