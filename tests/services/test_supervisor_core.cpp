// SupervisorCore in-process (services/common/supervisor_core.hpp): every mode transition and
// safety rule that the stack tests reach only through processes, with every reason string.
// Inputs are estimates at points found with the kinematics library (core_fixtures.hpp).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core_fixtures.hpp"
#include "supervisor_core.hpp"

namespace pkm::svc {
namespace {

using test::estimateAt;
using test::kAllAlive;

const Eigen::Vector2d kHome(0.30, 0.0);  // well inside, well conditioned (the rig's start)

class SupervisorCoreTest : public ::testing::Test {
 protected:
  SupervisorCoreTest() : m(test::rig()), g(kin::Geometry::fromMechanism(m)), core(m, cfg, {}) {}

  void bringUp() {
    ASSERT_EQ(core.onEstimate(estimateAt(g, kHome), kAllAlive), SupervisorStatus::kOk);
    ASSERT_EQ(core.mode(), Mode::kReady) << core.reason();
    core.notes().clear();
  }
  static TrajectoryRequest hold(std::uint32_t id, const Eigen::Vector2d& p, double duration) {
    TrajectoryRequest r;
    r.id = id;
    r.kind = TrajectoryKind::kHold;
    r.centre = p;
    r.duration = duration;
    return r;
  }

  model::Mechanism m;
  kin::Geometry g;
  SupervisorConfig cfg;
  SupervisorCore core;
};

TEST_F(SupervisorCoreTest, StartsInInitWaitingForThePeers) {
  EXPECT_EQ(core.mode(), Mode::kInit);
  EXPECT_EQ(core.reason(), "waiting for the gateway and the estimator");
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(core.takeChanged());
  EXPECT_FALSE(core.takeChanged());
}

TEST_F(SupervisorCoreTest, InitNamesTheMissingPeerThenIsReadyWhenEveryPeerIsAlive) {
  core.onEstimate(estimateAt(g, kHome), {true, true, false});
  EXPECT_EQ(core.mode(), Mode::kInit);
  EXPECT_EQ(core.reason(), "waiting for the controller");
  core.onEstimate(estimateAt(g, kHome), {false, true, true});
  EXPECT_EQ(core.reason(), "waiting for the gateway");
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.reason(), "gateway, estimator and controller up");
  ASSERT_FALSE(core.notes().empty());
  const SupervisorNote& n = core.notes().back();
  EXPECT_EQ(n.kind, SupervisorNote::Kind::kModeChange);
  EXPECT_EQ(n.from, Mode::kInit);
  EXPECT_EQ(n.to, Mode::kReady);
  EXPECT_EQ(n.text, "gateway, estimator and controller up");
  EXPECT_GT(core.sigmaMin(), cfg.sigma_warn);
}

TEST_F(SupervisorCoreTest, MalformedEstimatesAreRejectedAndChangeNothing) {
  bringUp();
  EstimateSample e = estimateAt(g, kHome);
  e.valid = false;
  EXPECT_EQ(core.onEstimate(e, kAllAlive), SupervisorStatus::kRejected);
  e = estimateAt(g, kHome);
  e.theta.resize(4);
  EXPECT_EQ(core.onEstimate(e, kAllAlive), SupervisorStatus::kRejected);
  e = estimateAt(g, kHome);
  e.X.x() = std::nan("");
  EXPECT_EQ(core.onEstimate(e, kAllAlive), SupervisorStatus::kRejected);
  e = estimateAt(g, kHome, /*residual=*/1.0);
  e.X.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(core.onEstimate(e, kAllAlive), SupervisorStatus::kRejected);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_TRUE(core.notes().empty());
}

TEST_F(SupervisorCoreTest, ResidualAboveTheLimitIsAnEstopThatOnlyAResetLeaves) {
  bringUp();
  core.onEstimate(estimateAt(g, kHome, 0.02), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "encoder-consistency residual 0.02 rad above 0.01");
  ASSERT_EQ(core.notes().size(), 1u);
  EXPECT_EQ(core.notes()[0].from, Mode::kReady);
  // Good estimates do not leave ESTOP; an operator hold does not either.
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  core.onOperator(OperatorAction::kHold, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.reason(), "operator reset");
}

TEST_F(SupervisorCoreTest, ANearlyStretchedChainHoldsAtTheWorkspaceLimit) {
  const Eigen::Vector2d edge = test::nearWorkspaceEdge(g, kHome);
  ASSERT_LT(test::chainMargin(g, edge), cfg.chain_margin);
  bringUp();
  core.onEstimate(estimateAt(g, edge), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  EXPECT_EQ(
      core.reason().rfind("workspace limit: a chain is nearly stretched or folded (|sin| = ", 0),
      0u)
      << core.reason();
  // The residual rule comes first.
  core.onEstimate(estimateAt(g, edge, 0.5), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "encoder-consistency residual 0.5 rad above 0.01");
}

TEST_F(SupervisorCoreTest, DegradedModeHoldsOnTheSingularCurveOfTheRemainingDrives) {
  // Paper Example 2: theta1, theta3 alone leave a singular curve inside the workspace.
  const Eigen::Vector2d S = test::singularPointOf13(g, kHome);
  ASSERT_NE(S, kHome) << "no singular curve of theta1, theta3 near the start";
  ASSERT_GT(test::chainMargin(g, S), cfg.chain_margin);
  bringUp();
  core.onEstimate(estimateAt(g, S), kAllAlive);  // all three drives: well conditioned there
  EXPECT_EQ(core.mode(), Mode::kReady) << core.reason();
  EXPECT_GT(core.sigmaMin(), cfg.sigma_hold);
  core.onOperator(OperatorAction::kMarkFaulted, 1, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  core.onEstimate(estimateAt(g, S), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  EXPECT_LT(core.sigmaMin(), 1e-6);
  EXPECT_EQ(core.reason().rfind("sigma_min(G^T) = ", 0), 0u) << core.reason();
  EXPECT_NE(core.reason().find(" rad/m below the hold threshold 1"), std::string::npos)
      << core.reason();
  // HOLD is kept (no new reason every cycle) until a reset.
  core.notes().clear();
  core.onEstimate(estimateAt(g, S), kAllAlive);
  EXPECT_TRUE(core.notes().empty());
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.reason(), "operator reset");
}

TEST_F(SupervisorCoreTest, OperatorMarksAndClearsADriveDegradedEntryAndExit) {
  bringUp();
  ASSERT_EQ(core.onOperator(OperatorAction::kMarkFaulted, 1, kAllAlive), SupervisorStatus::kOk);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.reason(), "operator marked theta2 faulted: degraded mode on the remaining drives");
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 2}));
  EXPECT_EQ(core.activeGeometry().num_actuated, 2);
  EXPECT_EQ(core.onOperator(OperatorAction::kClearFaulted, 1, kAllAlive), SupervisorStatus::kOk);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.reason(), "all drives available");
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1, 2}));
  // A joint that is not actuated, or an action out of range, is refused.
  EXPECT_EQ(core.onOperator(OperatorAction::kMarkFaulted, 4, kAllAlive),
            SupervisorStatus::kRejected);
  EXPECT_EQ(core.onOperator(static_cast<OperatorAction>(7), 0, kAllAlive),
            SupervisorStatus::kRejected);
  EXPECT_EQ(core.mode(), Mode::kReady);
}

TEST_F(SupervisorCoreTest, DriveFaultsFromTheGatewaySwitchToTheRemainingDrives) {
  bringUp();
  const std::vector<int> one{1}, none{}, two{0, 1};
  core.onDriveFaults(one);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.reason(), "drive fault reported: degraded mode on the remaining drives");
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 2}));
  core.notes().clear();
  core.onDriveFaults(one);  // the same set again: nothing
  EXPECT_TRUE(core.notes().empty());
  core.onDriveFaults(none);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.reason(), "all drives available");
  core.onDriveFaults(two);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "drive fault reported: fewer than 2 drives left");
}

// The drive fault table of supervisor_core.hpp, entry by entry (fault_code = source << 16 | code).
TEST(DriveFaultTable, CiA402CodesOfTheDriveDegradeOrFault) {
  using R = DriveFaultReaction;
  struct Case {
    std::uint32_t code;
    R reaction;
    const char* text;
  };
  for (const Case& c :
       {Case{0x00012310U, R::kDegraded, "over-current"}, Case{0x00012320U, R::kDegraded, "current"},
        Case{0x00014310U, R::kDegraded, "over-temperature"},
        Case{0x00014210U, R::kDegraded, "temperature"},
        Case{0x00018611U, R::kFault, "following error"},
        Case{0x00018612U, R::kFault, "position controller"},
        Case{0x00017121U, R::kFault, "motor blocked"}, Case{0x00017305U, R::kFault, "sensor"},
        Case{0x00013210U, R::kFault, "voltage"}, Case{0x00011000U, R::kDegraded, "drive fault"},
        Case{0x0001FF00U, R::kDegraded, "drive fault"},
        // gateway-side sources and the sim gateway: DEGRADED whatever the code
        Case{0x00028130U, R::kDegraded, "drive fault"},
        Case{0x00048611U, R::kDegraded, "drive fault"},
        Case{0x00063000U, R::kDegraded, "drive fault"},
        Case{0x00008611U, R::kDegraded, "drive fault"},
        Case{0x00006100U, R::kDegraded, "drive fault"}}) {
    const DriveFaultClass k = driveFaultReaction(c.code);
    EXPECT_EQ(k.reaction, c.reaction) << std::hex << c.code;
    EXPECT_STREQ(k.text, c.text) << std::hex << c.code;
  }
}

TEST_F(SupervisorCoreTest, AFollowingErrorIsAFaultThatAResetAcknowledges) {
  bringUp();
  const std::vector<int> one{1}, none{};
  const std::vector<std::uint32_t> following{0x00018611U};
  ASSERT_EQ(core.onDriveFaults(one, following), SupervisorStatus::kOk);
  EXPECT_EQ(core.mode(), Mode::kFault);
  EXPECT_EQ(core.reason(), "theta2: drive fault 8611h following error (drive fault table: FAULT)");
  core.notes().clear();
  core.onDriveFaults(one, following);  // the same report again: nothing
  EXPECT_TRUE(core.notes().empty());
  // The reset acknowledges it: degraded on the two others while the drive stays faulted.
  core.onOperator(OperatorAction::kReset, -1, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 2}));
  core.onDriveFaults(one, following);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  core.onDriveFaults(none);
  EXPECT_EQ(core.mode(), Mode::kReady);
  core.onDriveFaults(one, following);  // back after it had cleared: a new fault
  EXPECT_EQ(core.mode(), Mode::kFault);
}

TEST_F(SupervisorCoreTest, OverCurrentAndOverTemperatureDegradeACodeThatComesLaterCanFault) {
  bringUp();
  const std::vector<int> one{2};
  core.onDriveFaults(one, std::vector<std::uint32_t>{0x00012310U});
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1}));
  core.onDriveFaults(one, std::vector<std::uint32_t>{0x00014310U});
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  // joint_state shows the fault before drive_status brings its code (0: not known yet).
  const std::vector<int> other{1};
  core.onDriveFaults(other, std::vector<std::uint32_t>{0U});
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  core.onDriveFaults(other, std::vector<std::uint32_t>{0x00017305U});
  EXPECT_EQ(core.mode(), Mode::kFault);
  EXPECT_EQ(core.reason(), "theta2: drive fault 7305h sensor (drive fault table: FAULT)");
}

TEST_F(SupervisorCoreTest, FewerThanTwoDrivesIsAnEstopEvenForAFaultClassCode) {
  bringUp();
  const std::vector<int> two{0, 1};
  core.onDriveFaults(two, std::vector<std::uint32_t>{0x00012310U, 0x00018611U});
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "drive fault reported: fewer than 2 drives left");
  // Codes that do not match the joints, or a joint out of range: rejected, nothing changes.
  const std::vector<int> bad{99};
  EXPECT_EQ(core.onDriveFaults(two, std::vector<std::uint32_t>{1U}), SupervisorStatus::kRejected);
  EXPECT_EQ(core.onDriveFaults(bad), SupervisorStatus::kRejected);
  EXPECT_EQ(core.mode(), Mode::kEstop);
}

TEST_F(SupervisorCoreTest, AnOperatorFaultAndADriveFaultTogetherLeaveTooFewDrives) {
  bringUp();
  core.onOperator(OperatorAction::kMarkFaulted, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  const std::vector<int> drive{2};
  core.onDriveFaults(drive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "drive fault reported: fewer than 2 drives left");
}

TEST_F(SupervisorCoreTest, AFaultInHoldOrInitChangesTheDrivesNotTheMode) {
  core.onOperator(OperatorAction::kMarkFaulted, 2, kAllAlive);  // in INIT
  EXPECT_EQ(core.mode(), Mode::kInit);
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1}));
  core.onEstimate(estimateAt(g, kHome), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);  // up with a drive lost
  EXPECT_EQ(core.reason(), "gateway, estimator and controller up");
  core.onOperator(OperatorAction::kHold, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  EXPECT_EQ(core.reason(), "operator hold");
  core.onOperator(OperatorAction::kClearFaulted, 2, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kHold);
  EXPECT_EQ(core.activeJoints(), (std::vector<int>{0, 1, 2}));
}

TEST_F(SupervisorCoreTest, OperatorEstopHoldEnableAndRefusedReset) {
  bringUp();
  core.takeChanged();
  core.onOperator(OperatorAction::kEnable, 0, kAllAlive);  // the gateway's business
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_TRUE(core.takeChanged());  // but published again
  core.onOperator(OperatorAction::kEstop, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "operator emergency stop");
  core.onOperator(OperatorAction::kReset, 0, {true, false, true});
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "reset refused: estimator not running");
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
}

TEST_F(SupervisorCoreTest, AResetBeforeAnyEstimateOrInInitDoesNothing) {
  core.onOperator(OperatorAction::kReset, 0, {false, true, true});
  EXPECT_EQ(core.mode(), Mode::kInit);
  EXPECT_EQ(core.reason(), "waiting for the gateway and the estimator");
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);  // no estimate yet
  EXPECT_EQ(core.mode(), Mode::kInit);
}

TEST_F(SupervisorCoreTest, LostPeersStopTheStackAndEveryLostPeerIsNamedOnce) {
  bringUp();
  core.watchPeers(kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
  core.watchPeers({true, true, false});
  EXPECT_EQ(core.mode(), Mode::kEstop);
  EXPECT_EQ(core.reason(), "controller lost (liveliness)");
  core.watchPeers({true, true, false});  // reported already
  EXPECT_EQ(core.reason(), "controller lost (liveliness)");
  core.watchPeers({true, false, false});  // the estimator follows: appended
  EXPECT_EQ(core.reason(), "controller lost (liveliness); estimator lost (liveliness)");
  // Back, reset: READY; lost again: ESTOP again.
  core.watchPeers(kAllAlive);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
  core.watchPeers({false, false, true});
  EXPECT_EQ(core.reason(), "gateway lost (liveliness); estimator lost (liveliness)");
}

TEST_F(SupervisorCoreTest, APeerNeverSeenIsNotLost) {
  core.watchPeers({true, true, false});
  EXPECT_EQ(core.mode(), Mode::kInit);
  EXPECT_EQ(core.reason(), "waiting for the gateway and the estimator");
}

TEST_F(SupervisorCoreTest, ATrajectoryIsAcceptedRunsAndFinishes) {
  bringUp();
  core.onEstimate(estimateAt(g, kHome, 0.0, 1'000'000'000), kAllAlive);
  core.onTrajectory(hold(5, kHome, 2.0));
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(core.reason(), "trajectory 5 accepted for all drives");
  EXPECT_EQ(core.acceptedTrajectory(), 5u);
  core.onEstimate(estimateAt(g, kHome, 0.0, 2'900'000'000), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kRunning);
  core.onEstimate(estimateAt(g, kHome, 0.0, 3'100'000'000), kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.reason(), "trajectory finished");
  EXPECT_EQ(core.acceptedTrajectory(), 5u);  // still the last accepted
}

TEST_F(SupervisorCoreTest, ADriveLostWhileRunningDropsTheTrajectory) {
  bringUp();
  core.onTrajectory(hold(6, kHome, 0.0));
  ASSERT_EQ(core.mode(), Mode::kRunning);
  core.onOperator(OperatorAction::kMarkFaulted, 0, kAllAlive);
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.acceptedTrajectory(), 0u);
  EXPECT_FALSE(core.running());
  core.onTrajectory(hold(7, kHome, 0.0));
  EXPECT_EQ(core.mode(), Mode::kDegraded);
  EXPECT_EQ(core.reason(), "trajectory 7 accepted for the remaining drives");
  EXPECT_EQ(core.acceptedTrajectory(), 7u);
  core.onOperator(OperatorAction::kHold, 0, kAllAlive);  // HOLD clears it too
  EXPECT_EQ(core.acceptedTrajectory(), 0u);
}

TEST_F(SupervisorCoreTest, TrajectoriesAreRejectedWithTheReason) {
  core.onTrajectory(hold(3, kHome, 1.0));  // in INIT
  EXPECT_EQ(core.rejectedTrajectory(), 3u);
  EXPECT_EQ(core.reason(), "trajectory 3 rejected: mode is INIT");
  ASSERT_FALSE(core.notes().empty());
  EXPECT_EQ(core.notes().back().kind, SupervisorNote::Kind::kTrajectoryRejected);
  EXPECT_EQ(core.notes().back().text, "trajectory 3 rejected: mode is INIT");
  bringUp();
  TrajectoryRequest c;
  c.id = 9;
  c.kind = TrajectoryKind::kCircle;
  c.centre = kHome;
  c.radius = 0.0;
  c.frequency = 1.0;
  core.onTrajectory(c);
  EXPECT_EQ(core.reason(), "trajectory 9 rejected: circle radius must be positive");
  EXPECT_EQ(core.mode(), Mode::kReady);
  TrajectoryRequest w;
  w.id = 10;
  w.kind = static_cast<TrajectoryKind>(3);  // waypoints: not supported
  core.onTrajectory(w);
  EXPECT_EQ(core.reason(), "trajectory 10 rejected: unsupported trajectory kind 3");
  // Across the workspace edge: the trajectory check says why.
  core.onTrajectory(hold(11, test::nearWorkspaceEdge(g, kHome), 1.0));
  EXPECT_EQ(core.rejectedTrajectory(), 11u);
  EXPECT_EQ(core.reason().rfind("trajectory 11 rejected: ", 0), 0u) << core.reason();
  EXPECT_GT(core.reason().size(), std::string("trajectory 11 rejected: ").size());
  core.onOperator(OperatorAction::kHold, 0, kAllAlive);
  core.onTrajectory(hold(12, kHome, 1.0));
  EXPECT_EQ(core.reason(), "trajectory 12 rejected: mode is HOLD");
  // Id 0 and an id seen before are ignored.
  core.onTrajectory(hold(0, kHome, 1.0));
  core.onTrajectory(hold(12, kHome, 1.0));
  EXPECT_EQ(core.rejectedTrajectory(), 12u);
  core.onOperator(OperatorAction::kReset, 0, kAllAlive);
  core.onTrajectory(hold(12, kHome, 1.0));
  EXPECT_EQ(core.mode(), Mode::kReady);
  EXPECT_EQ(core.acceptedTrajectory(), 0u);
}

TEST_F(SupervisorCoreTest, AReasonIsAtMost255Characters) {
  bringUp();
  TrajectoryRequest w;
  w.id = 4'000'000'000u;
  w.kind = static_cast<TrajectoryKind>(0xFFFFFFFFu);
  core.onTrajectory(w);
  EXPECT_EQ(core.reason(), "trajectory 4000000000 rejected: unsupported trajectory kind -1");
  core.watchPeers({false, false, false});
  for (int k = 0; k < 20; ++k) {
    core.watchPeers(kAllAlive);
    core.watchPeers({false, false, false});
  }
  EXPECT_EQ(core.reason().size(), 255u);
  EXPECT_EQ(core.reason().rfind("gateway lost (liveliness); estimator lost (liveliness)", 0), 0u);
}

}  // namespace
}  // namespace pkm::svc
