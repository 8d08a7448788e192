// Fault tests of the stack (real processes, real DDS, lock-step): killed processes,
// malformed and hostile samples, degraded mode.

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/SVD>

#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

bool allZero(const msg::JointState& js) {
  for (double t : js.torque()) {
    if (t != 0.0) return false;
  }
  return true;
}

bool reasonHas(const msg::SupervisorState& s, const std::string& text) {
  return std::string(s.reason().c_str()).find(text) != std::string::npos;
}

void bringUpAndRun(Stack& stack, std::uint32_t id, double duration) {
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  stack.trajectory->write(circle(id, 0.30, 0.0, 0.08, 1.0, duration));
  ASSERT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [&](const auto& x) { return x.trajectory_id() == id; }, 60s))
      << stack.logs();
}

// A PKI made by deploy/security/make-pki.sh in a directory of its own, removed afterwards.
class TempPki {
 public:
  TempPki() : dir_("/tmp/pkm-stack-pki-" + std::to_string(getpid())) {
    const std::string cmd = std::string(PKM_MAKE_PKI) + " " + dir_ + " > /dev/null";
    ok_ = std::system(("rm -rf " + dir_).c_str()) == 0 && std::system(cmd.c_str()) == 0;
  }
  ~TempPki() { std::system(("rm -rf " + dir_).c_str()); }
  TempPki(const TempPki&) = delete;
  TempPki& operator=(const TempPki&) = delete;
  bool ok() const { return ok_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool ok_ = false;
};

// kill -9 the controller while it runs a circle: the gateway's own watchdog zeroes the torque
// within its 5 cycles, the supervisor reports the loss; restart, reset, and it runs again.
void killedControllerIsCaughtByTheWatchdogAndTheStackRecovers(Stack& stack) {
  stack.startAll();
  bringUpAndRun(stack, 11, 30.0);
  // The newest cycle so far (older samples, from before the circle, had zero torque too).
  msg::JointState js;
  std::uint64_t before_kill = 0;
  while (stack.joint_state->take(js)) before_kill = std::max(before_kill, js.stamp().cycle());
  stack.kill9("controller");
  // The first joint_state with zero torque after the kill.
  ASSERT_TRUE(stack.waitFor<msg::JointState>(
      *stack.joint_state,
      [&](const auto& j) { return j.stamp().cycle() > before_kill && allZero(j); }, 30s, &js))
      << stack.logs();
  // Counted from what the gateway itself accepted, not from what this test's (best-effort)
  // reader happened to see: drive_status carries the cycle of the newest command it accepted.
  // Any status from the zero-torque cycle on was published after the controller's last one.
  msg::DriveStatus ds;
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [&](const auto& d) { return d.cycle() >= js.stamp().cycle(); }, 30s,
      &ds))
      << stack.logs();
  const std::uint64_t last_command = ds.last_command_cycle();
  ASSERT_GT(last_command, 0u);
  ASSERT_LT(last_command, js.stamp().cycle());
  const std::uint64_t cycles = js.stamp().cycle() - last_command;
  std::printf("watchdog: zero torque %llu cycles after the last accepted command\n",
              static_cast<unsigned long long>(cycles));
  // 5 cycles of watchdog plus the one-cycle application delay of the design.
  EXPECT_LE(cycles, 5u + 1u);
  // After commands had come, each cycle without one is a late cycle.
  EXPECT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto& d) { return d.late_cycles() >= 5; }, 30s))
      << stack.logs();
  msg::SupervisorState s;
  ASSERT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [](const auto& x) { return x.mode() == msg::MODE_ESTOP; }, 30s, &s))
      << stack.logs();
  EXPECT_TRUE(reasonHas(s, "controller lost")) << s.reason().c_str();
  // Restart, reset, enable: the stack runs again.
  stack.start("controller");
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto&) { return true; }, 10s));
  // Reset until the supervisor is READY (the new controller matched), then enable until the
  // gateway shows the drives taken: a supervisor that went back to ESTOP for a moment after
  // the reset (a peer not yet seen alive) latches the gateway again, and wants another reset.
  bool enabled = false;
  for (int attempt = 0; attempt < 20 && !enabled; ++attempt) {
    stack.operatorCommand(msg::OPERATOR_RESET);
    if (!stack.waitMode(msg::MODE_READY, 2s)) continue;
    stack.operatorCommand(msg::OPERATOR_ENABLE);
    enabled = stack.waitFor<msg::DriveStatus>(
        *stack.drive_status,
        [](const auto& d) {
          return !d.state().empty() && std::all_of(d.state().begin(), d.state().end(), [](auto x) {
            return x == msg::DRIVE_ENABLED || x == msg::DRIVE_QUICK_STOP;
          });
        },
        2s);
  }
  ASSERT_TRUE(enabled) << stack.logs();
  const double rms = runCircle(stack, 12, 1.0, 2.0);
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 1e-3) << stack.logs();
}

TEST(StackFaults, KilledControllerIsCaughtByTheWatchdogAndTheStackRecovers) {
  Stack stack;
  killedControllerIsCaughtByTheWatchdogAndTheStackRecovers(stack);
}

// The same with DDS Security on (issue 12): liveliness and the gateway's watchdog are the
// same over secured DDS, and the restarted controller authenticates and matches again.
TEST(StackFaults, SecuredKilledControllerIsCaughtByTheWatchdogAndTheStackRecovers) {
  TempPki pki;
  ASSERT_TRUE(pki.ok()) << "make-pki.sh failed";
  Stack stack(PKM_RIG_CONFIG, true, false, pki.dir());
  killedControllerIsCaughtByTheWatchdogAndTheStackRecovers(stack);
}

TEST(StackFaults, KilledEstimatorStopsTheStackAndSaysWhy) {
  Stack stack;
  stack.startAll();
  bringUpAndRun(stack, 21, 30.0);
  stack.kill9("estimator");
  msg::SupervisorState s;
  // The controller falls silent with it (no ee_state): the reason names every peer lost, in
  // the order the supervisor noticed them; the estimator must be among them.
  ASSERT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor,
      [](const auto& x) { return x.mode() == msg::MODE_ESTOP && reasonHas(x, "estimator lost"); },
      30s, &s))
      << stack.logs() << "\nlast reason: " << s.reason().c_str();
  msg::JointState js;
  EXPECT_TRUE(stack.waitFor<msg::JointState>(
      *stack.joint_state,
      [](const auto& j) { return allZero(j) && j.drive_state()[0] == msg::DRIVE_DISABLED; }, 30s,
      &js))
      << stack.logs();
}

TEST(StackFaults, KilledSupervisorDisablesTheDrives) {
  Stack stack;
  stack.startAll();
  bringUpAndRun(stack, 31, 30.0);
  stack.kill9("supervisor");
  msg::DriveStatus ds;
  std::string said = "(no drive_status)";  // the newest message, for a failure's report
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status,
      [&](const auto& d) {
        said = d.message().c_str();
        return said.find("supervisor lost") != std::string::npos;
      },
      30s, &ds))
      << stack.logs() << "\nthe gateway's last drive_status message: " << said;
  EXPECT_EQ(ds.state()[0], msg::DRIVE_DISABLED);
  msg::JointState js;
  EXPECT_TRUE(stack.waitFor<msg::JointState>(
      *stack.joint_state, [](const auto& j) { return allZero(j); }, 30s, &js));
}

// Hostile samples on every input topic: rejected and counted, and nothing moves.
TEST(StackFaults, MalformedAndHostileSamplesAreRejectedAndNothingMoves) {
  Stack stack;
  stack.start("supervisor");
  stack.start("estimator");
  stack.start("gateway");  // no controller: only the hostile writer commands
  // Without a controller the supervisor stays in INIT; wait for the gateway instead.
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto&) { return true; }, 30s))
      << stack.logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  dds::Writer<msg::DriveCommand> bad_cmd(stack.participant(), dds::kDriveCommandTopic,
                                         "drive_command_lockstep_writer");
  dds::Writer<msg::JointState> bad_js(stack.participant(), dds::kJointStateTopic,
                                      "joint_state_lockstep_writer");
  dds::Writer<msg::OperatorCommand> bad_op(stack.participant(), dds::kOperatorCommandTopic,
                                           "operator_command_writer");
  ASSERT_TRUE(bad_cmd.waitForReaders(2, 10s));  // gateway + supervisor
  msg::EndEffectorState ee0;
  ASSERT_TRUE(stack.waitFor<msg::EndEffectorState>(
      *stack.ee_state, [](const auto& e) { return e.valid(); }, 10s, &ee0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto latestCycle = [&]() {
    msg::JointState js;
    std::uint64_t c = 0;
    stack.waitFor<msg::JointState>(
        *stack.joint_state,
        [&](const auto& j) {
          c = j.stamp().cycle();
          return true;
        },
        5s, &js);
    return c;
  };
  const auto send = [&](std::vector<double> torque, std::int64_t cycle_offset,
                        std::vector<int> joints = {0, 1, 2}) {
    msg::DriveCommand c;
    const std::uint64_t k = latestCycle();
    c.stamp().cycle(static_cast<std::uint64_t>(static_cast<std::int64_t>(k) + cycle_offset));
    c.joint(joints);
    c.torque(torque);
    bad_cmd.write(c);
  };
  send({nan, 0.1, 0.1}, 0);
  send({inf, 0.1, 0.1}, 0);
  send({1000.0, 0.1, 0.1}, 0);          // far above the 5 N m limit
  send({0.5, 0.5, 0.5}, -10);           // stale
  send({0.5, 0.5, 0.5}, +5);            // future
  send({0.5, 0.5}, 0, {0, 1});          // wrong size
  send({0.5, 0.5, 0.5}, 0, {0, 1, 4});  // wrong joints
  // An out-of-range enum on the operator topic.
  msg::OperatorCommand op;
  op.sequence_number(999);
  op.action(static_cast<msg::OperatorAction>(77));
  bad_op.write(op);
  // Malformed joint_states to the estimator: NaN, wrong size, a repeated cycle.
  msg::JointState js;
  js.stamp().cycle(1);  // far in the past: repeated/old
  js.joint({0, 1, 2});
  js.position({0.1, 0.2, 0.3});
  bad_js.write(js);
  js.stamp().cycle(latestCycle() + 1000000);
  js.position({nan, 0.2, 0.3});
  bad_js.write(js);
  js.position({0.1, 0.2});
  js.joint({0, 1});
  bad_js.write(js);
  // The gateway counts 7 rejected commands and the bad operator command.
  msg::DriveStatus ds;
  EXPECT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto& d) { return d.rejected_commands() >= 8; }, 30s, &ds))
      << "rejected " << ds.rejected_commands() << "\n"
      << stack.logs();
  // The estimator counts the three malformed joint_states.
  msg::EndEffectorState ee;
  EXPECT_TRUE(stack.waitFor<msg::EndEffectorState>(
      *stack.ee_state, [](const auto& e) { return e.rejected_inputs() >= 3; }, 30s, &ee));
  // Nothing moved: zero torque all along, the end-effector where it was.
  EXPECT_TRUE(ee.valid());
  EXPECT_LT(std::hypot(ee.x() - ee0.x(), ee.y() - ee0.y()), 1e-9);
  msg::JointState now;
  ASSERT_TRUE(stack.waitFor<msg::JointState>(
      *stack.joint_state, [](const auto&) { return true; }, 5s, &now));
  EXPECT_TRUE(allZero(now));
  // No valid command ever came, so the cycles the gateway ran on its lock-step timeout are not
  // late cycles: the loop was never closed.
  EXPECT_GT(ds.cycles(), 5u);
  EXPECT_EQ(ds.late_cycles(), 0u);
}

// A straight move from the start point that crosses the singular curve of theta1, theta3 (the
// actuation left when theta2 fails) while theta1..3 stay well conditioned. Found here with the
// kinematics library, independently of the supervisor's check.
Eigen::Vector2d crossingTarget(const kin::Geometry& g3, const Eigen::Vector2d& start) {
  const kin::Geometry g13 = g3.withActuated(std::vector<int>{0, 2});
  const auto det13 = [&](const Eigen::Vector2d& X) {
    kin::JointVector q;
    if (kin::inverseKinematics(g13, X, g13.branch, q) != kin::Status::kOk) return std::nan("");
    kin::VelocityMap J;
    kin::velocityMap(g13, q, J);
    kin::ActuationJacobianT GT;
    kin::actuationJacobianT(g13, J, GT);
    return GT(0, 0) * GT(1, 1) - GT(0, 1) * GT(1, 0);
  };
  for (double r = 0.03; r <= 0.12; r += 0.01) {
    for (int k = 0; k < 36; ++k) {
      const Eigen::Vector2d B =
          start + r * Eigen::Vector2d(std::cos(k * 0.1745), std::sin(k * 0.1745));
      const double d0 = det13(start), d1 = det13(B);
      if (std::isfinite(d0) && std::isfinite(d1) && d0 * d1 < 0) return B;
    }
  }
  return start;
}

TEST(StackFaults, DegradedModeRejectsATrajectoryAcrossTheTwoActuatorSingularCurve) {
  const kin::Geometry g = kin::Geometry::fromMechanism(model::loadMechanism(PKM_RIG_CONFIG));
  const Eigen::Vector2d start(0.30, 0.0);  // the gateway's initial point in the rig config
  const Eigen::Vector2d B = crossingTarget(g, start);
  ASSERT_GT((B - start).norm(), 0.0) << "no crossing found near the start";
  Stack stack;
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  const auto move = [](std::uint32_t id, const Eigen::Vector2d& p) {
    msg::Trajectory t;
    t.id(id);
    t.kind(msg::TRAJECTORY_POINT_TO_POINT);
    t.center_x(p.x());
    t.center_y(p.y());
    t.duration(2.0);
    return t;
  };
  // theta2 faulted: DEGRADED on theta1, theta3, and the move is rejected with the reason.
  stack.operatorCommand(msg::OPERATOR_MARK_FAULTED, 1);
  ASSERT_TRUE(stack.waitMode(msg::MODE_DEGRADED, 10s)) << stack.logs();
  stack.trajectory->write(move(41, B));
  msg::SupervisorState s;
  ASSERT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [](const auto& x) { return x.rejected_trajectory() == 41; }, 10s, &s))
      << stack.logs();
  EXPECT_NE(s.accepted_trajectory(), 41u);
  EXPECT_GT(std::string(s.reason().c_str()).size(), 0u);
  std::printf("degraded: %s\n", s.reason().c_str());
  // All three drives again: the same move is accepted.
  stack.operatorCommand(msg::OPERATOR_CLEAR_FAULTED, 1);
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 10s)) << stack.logs();
  stack.trajectory->write(move(42, B));
  EXPECT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [](const auto& x) { return x.accepted_trajectory() == 42; }, 10s, &s))
      << s.reason().c_str() << "\n"
      << stack.logs();
}

// ---- the four-chain variant with drives lost ---------------------------------------------

struct DegradedRun {
  double rms = -1.0;        // the controller's RMS error over the motion
  int samples = 0;          // joint_state samples seen during the run
  int lost_torque = 0;      // of them, a lost drive with a torque other than zero
  double max_active = 0.0;  // N m, the largest torque of a remaining drive
};

// Runs trajectory t and watches every joint_state until the controller has finished it.
DegradedRun runWatching(Stack& stack, const msg::Trajectory& t, const std::vector<int>& lost) {
  DegradedRun run;
  stack.trajectory->write(t);
  msg::SupervisorState s;
  EXPECT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [&](const auto& x) { return x.accepted_trajectory() == t.id(); }, 10s, &s))
      << s.reason().c_str() << "\n"
      << stack.logs();
  bool started = false;
  const auto until = std::chrono::steady_clock::now() + 120s;
  while (std::chrono::steady_clock::now() < until && run.rms < 0.0) {
    stack.joint_state->wait(50ms);
    msg::JointState js;
    while (stack.joint_state->take(js)) {
      if (!started) continue;
      ++run.samples;
      for (std::size_t k = 0; k < js.torque().size(); ++k) {
        const bool is_lost = std::find(lost.begin(), lost.end(), js.joint()[k]) != lost.end();
        if (is_lost && js.torque()[k] != 0.0) ++run.lost_torque;
        if (!is_lost) run.max_active = std::max(run.max_active, std::fabs(js.torque()[k]));
      }
    }
    msg::ControllerStatus c;
    while (stack.controller->take(c)) {
      if (c.trajectory_id() == t.id()) started = true;
      if (started && c.trajectory_id() == 0) run.rms = c.rms_error();
    }
  }
  return run;
}

double sigmaMinOf(const kin::Geometry& g, const std::vector<int>& joints,
                  const Eigen::Vector2d& X) {
  const kin::Geometry ga = g.withActuated(joints);
  kin::JointVector q;
  if (kin::inverseKinematics(ga, X, ga.branch, q) != kin::Status::kOk) return std::nan("");
  kin::VelocityMap J;
  if (kin::velocityMap(ga, q, J) != kin::Status::kOk) return std::nan("");
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(ga, J, GT);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(GT)).singularValues()(1);
}

// deploy/config/four-chain.yaml (d = 2) through the real processes, drives marked faulted by
// the operator: theta3 lost, the remaining three (still redundant) track the demo circle;
// theta1 lost too, theta2 and theta4 (exactly actuated, Example 2) track it as well, clear of
// their singular curve (sigma_min(G^T) >= 2.1 rad/m on it, computed here); the lost drives get
// exactly zero torque throughout. Then theta3, theta4 alone at the start point, 0.41 rad/m from
// their singular curve's sigma = 0: HOLD; and a third drive lost: ESTOP.
TEST(StackFaults, FourChainRigRunsWithOneAndWithTwoDrivesLost) {
  const kin::Geometry g = kin::Geometry::fromMechanism(model::loadMechanism(PKM_FOUR_CHAIN_CONFIG));
  const Eigen::Vector2d home(0.30, 0.0);
  double worst = 1e9;
  for (int k = 0; k < 360; ++k) {
    const double a = k * std::numbers::pi / 180.0;
    worst = std::min(
        worst, sigmaMinOf(g, {1, 3}, home + 0.08 * Eigen::Vector2d(std::cos(a), std::sin(a))));
  }
  ASSERT_GT(worst, 2.0) << "theta2, theta4 on the demo circle";
  ASSERT_LT(sigmaMinOf(g, {2, 3}, home), 1.0) << "theta3, theta4 at the start point";

  Stack stack(PKM_FOUR_CHAIN_CONFIG);
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  const auto degradedOn = [&](std::vector<int> joints) {
    msg::SupervisorState s;
    const bool ok = stack.waitFor<msg::SupervisorState>(
        *stack.supervisor,
        [&](const auto& x) {
          return x.mode() == msg::MODE_DEGRADED &&
                 std::vector<int>(x.active_joints().begin(), x.active_joints().end()) == joints;
        },
        10s, &s);
    return ok;
  };

  stack.operatorCommand(msg::OPERATOR_MARK_FAULTED, 2);
  ASSERT_TRUE(degradedOn({0, 1, 3})) << stack.logs();
  const DegradedRun three = runWatching(stack, circle(71, 0.30, 0.0, 0.08, 1.0, 2.0), {2});
  std::printf("four-chain, theta3 lost: RMS %.3g mm, max remaining torque %.3g N m, %d samples\n",
              three.rms * 1e3, three.max_active, three.samples);
  EXPECT_GT(three.rms, 0.0);
  EXPECT_LT(three.rms, 0.5e-3);
  EXPECT_GT(three.samples, 1000);
  EXPECT_EQ(three.lost_torque, 0);
  EXPECT_GT(three.max_active, 0.0);

  stack.operatorCommand(msg::OPERATOR_MARK_FAULTED, 0);
  ASSERT_TRUE(degradedOn({1, 3})) << stack.logs();
  const DegradedRun two = runWatching(stack, circle(72, 0.30, 0.0, 0.08, 1.0, 2.0), {0, 2});
  std::printf("four-chain, theta1 and theta3 lost: RMS %.3g mm, max torque %.3g N m, %d samples\n",
              two.rms * 1e3, two.max_active, two.samples);
  EXPECT_GT(two.rms, 0.0);
  EXPECT_LT(two.rms, 1e-3);
  EXPECT_GT(two.samples, 1000);
  EXPECT_EQ(two.lost_torque, 0);

  // Back to the start point on theta2, theta4, then theta3 back and theta2 lost: theta3, theta4.
  msg::Trajectory p2p;
  p2p.id(73);
  p2p.kind(msg::TRAJECTORY_POINT_TO_POINT);
  p2p.center_x(home.x());
  p2p.center_y(home.y());
  p2p.duration(1.0);
  const DegradedRun back = runWatching(stack, p2p, {0, 2});
  EXPECT_EQ(back.lost_torque, 0);
  stack.operatorCommand(msg::OPERATOR_CLEAR_FAULTED, 2);
  ASSERT_TRUE(degradedOn({1, 2, 3})) << stack.logs();
  stack.operatorCommand(msg::OPERATOR_MARK_FAULTED, 1);
  msg::SupervisorState s;
  ASSERT_TRUE(stack.waitMode(msg::MODE_HOLD, 10s, &s)) << stack.logs();
  EXPECT_EQ(std::vector<int>(s.active_joints().begin(), s.active_joints().end()),
            (std::vector<int>{2, 3}));
  EXPECT_TRUE(reasonHas(s, "below the hold threshold")) << s.reason().c_str();
  std::printf("four-chain, theta3, theta4 left at the start point: %s\n", s.reason().c_str());
  stack.operatorCommand(msg::OPERATOR_MARK_FAULTED, 2);
  ASSERT_TRUE(stack.waitMode(msg::MODE_ESTOP, 10s, &s)) << stack.logs();
  EXPECT_TRUE(reasonHas(s, "fewer than 2 drives left")) << s.reason().c_str();
}

}  // namespace
}  // namespace pkm::test
