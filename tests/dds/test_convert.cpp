// libs/dds/convert: every topic's sample to the plain type its consumer takes and back, field
// by field against values the test writes itself; values out of an enum's range are carried
// for the receiver to refuse; and the conversions the nodes run every cycle do not allocate
// once the samples are sized (sizeFor), as the nodes size them at configure time.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "allocation_guard.hpp"
#include "pkm/dds/convert.hpp"

namespace pkm::dds {
namespace {

using svc::DriveState;
using svc::Mode;
using svc::OperatorAction;

TEST(Convert, SamplesInCarryEveryFieldTheConsumerTakes) {
  msg::JointState js;
  js.stamp().cycle(41);
  js.stamp().time_ns(123456789);
  js.joint({0, 2, 5});
  js.position({0.25, -1.5, 3.0});
  js.drive_state({msg::DRIVE_ENABLED, msg::DRIVE_FAULT, msg::DRIVE_FAULT});
  const svc::JointSample j = jointSample(js);
  EXPECT_EQ(j.cycle, 41u);
  ASSERT_EQ(j.joints.size(), 3u);
  EXPECT_EQ(j.joints[1], 2);
  EXPECT_EQ(j.positions[2], 3.0);
  EXPECT_EQ(toStamp(js.stamp()).time_ns, 123456789);
  std::vector<int> faulted;
  faultedJoints(js, faulted);
  EXPECT_EQ(faulted, (std::vector<int>{2, 5}));

  msg::DriveStatus ds;
  ds.joint({1, 4, 99});
  ds.fault_code({0x2310U, 0x8611U, 0x1U});
  std::array<std::uint32_t, kin::kMaxJoints> codes{};
  codes.fill(7U);
  faultCodesByJoint(ds, codes);
  EXPECT_EQ(codes[1], 0x2310U);
  EXPECT_EQ(codes[4], 0x8611U);
  EXPECT_EQ(codes[0], 0U) << "a joint drive_status does not name is cleared";
  EXPECT_EQ(codes[2], 0U);

  msg::DriveCommand cmd;
  cmd.stamp().cycle(40);
  cmd.stamp().time_ns(5);
  cmd.joint({0, 1});
  cmd.torque({0.5, -0.75});
  const svc::DriveCommandView c = driveCommand(cmd);
  EXPECT_EQ(c.stamp.cycle, 40u);
  EXPECT_EQ(c.stamp.time_ns, 5);
  ASSERT_EQ(c.torque.size(), 2u);
  EXPECT_EQ(c.torque[1], -0.75);
  EXPECT_EQ(c.joints[1], 1);

  msg::OperatorCommand op;
  op.sequence_number(9);
  op.action(msg::OPERATOR_MARK_FAULTED);
  op.joint(2);
  const svc::OperatorCommandSample o = operatorCommand(op);
  EXPECT_EQ(o.sequence_number, 9u);
  EXPECT_EQ(o.action, OperatorAction::kMarkFaulted);
  EXPECT_EQ(o.joint, 2);
  op.action(static_cast<msg::OperatorAction>(42));
  EXPECT_EQ(static_cast<std::uint32_t>(operatorCommand(op).action), 42u) << "carried, not mapped";

  msg::SupervisorState sup;
  sup.mode(msg::MODE_DEGRADED);
  sup.accepted_trajectory(17);
  sup.active_joints({0, 2});
  const svc::SupervisorSample s = supervisorSample(sup);
  EXPECT_EQ(s.mode, Mode::kDegraded);
  EXPECT_EQ(s.accepted_trajectory, 17u);
  ASSERT_EQ(s.active_joints.size(), 2u);
  EXPECT_EQ(s.active_joints[1], 2);

  msg::EndEffectorState ee;
  ee.stamp().cycle(40);
  ee.stamp().time_ns(77);
  ee.valid(true);
  ee.x(0.3);
  ee.y(-0.01);
  ee.vx(0.02);
  ee.vy(0.5);
  ee.theta({0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  ee.residual(1e-6);
  const svc::ControllerEstimate ce = controllerEstimate(ee);
  EXPECT_TRUE(ce.valid);
  EXPECT_EQ(ce.X, Eigen::Vector2d(0.3, -0.01));
  EXPECT_EQ(ce.X_dot, Eigen::Vector2d(0.02, 0.5));
  EXPECT_EQ(ce.cycle, 40u);
  EXPECT_EQ(ce.time_ns, 77);
  const svc::EstimateSample se = estimateSample(ee);
  EXPECT_TRUE(se.valid);
  ASSERT_EQ(se.theta.size(), 6);
  EXPECT_EQ(se.theta(4), 0.5);
  EXPECT_EQ(se.residual, 1e-6);
  EXPECT_EQ(se.time_ns, 77);
  ee.theta().assign(17, 0.0);  // more angles than any mechanism has: not usable
  EXPECT_FALSE(estimateSample(ee).valid);

  msg::Trajectory t;
  t.id(5);
  t.kind(msg::TRAJECTORY_CIRCLE);
  t.duration(4.0);
  t.center_x(0.31);
  t.center_y(-0.02);
  t.radius(0.07);
  t.frequency(0.5);
  const svc::TrajectoryRequest r = trajectoryRequest(t);
  EXPECT_EQ(r.id, 5u);
  EXPECT_EQ(r.kind, svc::TrajectoryKind::kCircle);
  EXPECT_EQ(r.duration, 4.0);
  EXPECT_EQ(r.centre, Eigen::Vector2d(0.31, -0.02));
  EXPECT_EQ(r.radius, 0.07);
  EXPECT_EQ(r.frequency, 0.5);
}

TEST(Convert, SamplesOutCarryEveryField) {
  const std::vector<int> joints{0, 1, 3};
  msg::JointState js;
  sizeFor(joints, js);
  EXPECT_EQ(js.joint(), joints);
  const std::array<double, 3> pos{0.1, 0.2, 0.3}, vel{-1, -2, -3}, tau{4, 5, 6};
  const std::array<DriveState, 3> st{DriveState::kEnabled, DriveState::kQuickStop,
                                     DriveState::kFault};
  toMsg(svc::JointStateOut{{12, 34}, pos, vel, tau, st}, js);
  EXPECT_EQ(js.stamp().cycle(), 12u);
  EXPECT_EQ(js.stamp().time_ns(), 34);
  EXPECT_EQ(js.position(), std::vector<double>(pos.begin(), pos.end()));
  EXPECT_EQ(js.velocity(), std::vector<double>(vel.begin(), vel.end()));
  EXPECT_EQ(js.torque(), std::vector<double>(tau.begin(), tau.end()));
  EXPECT_EQ(js.drive_state(), (std::vector<msg::DriveState>{
                                  msg::DRIVE_ENABLED, msg::DRIVE_QUICK_STOP, msg::DRIVE_FAULT}));

  msg::DriveStatus ds;
  sizeFor(joints, ds);
  const std::array<std::uint32_t, 3> codes{0, 0x4310U, 0};
  svc::DriveStatusOut out;
  out.time_ns = 99;
  out.cycle = 12;
  out.state = st;
  out.fault_code = codes;
  out.watchdog_tripped = true;
  out.rejected_commands = 3;
  out.watchdog_trips = 2;
  out.cycles = 12;
  out.latency_p50_us = 80;
  out.latency_p99_us = 300;
  out.latency_p999_us = 900;
  out.latency_max_us = 1200;
  out.late_cycles = 1;
  out.message = "watchdog: no valid command, zero torque";
  out.last_rejection = "stale";
  out.last_rejected_command_cycle = 9;
  out.last_rejection_cycle = 11;
  out.last_command_cycle = 10;
  toMsg(out, ds);
  EXPECT_EQ(ds.time_ns(), 99);
  EXPECT_EQ(ds.cycle(), 12u);
  EXPECT_EQ(ds.joint(), joints);
  EXPECT_EQ(ds.state()[2], msg::DRIVE_FAULT);
  EXPECT_EQ(ds.fault_code()[1], 0x4310U);
  EXPECT_TRUE(ds.watchdog_tripped());
  EXPECT_EQ(ds.rejected_commands(), 3u);
  EXPECT_EQ(ds.watchdog_trips(), 2u);
  EXPECT_EQ(ds.cycles(), 12u);
  EXPECT_EQ(ds.latency_p50_us(), 80);
  EXPECT_EQ(ds.latency_p99_us(), 300);
  EXPECT_EQ(ds.latency_p999_us(), 900);
  EXPECT_EQ(ds.latency_max_us(), 1200);
  EXPECT_EQ(ds.late_cycles(), 1u);
  EXPECT_EQ(ds.message().to_string(), "watchdog: no valid command, zero torque");
  EXPECT_EQ(ds.last_rejection().to_string(), "stale");
  EXPECT_EQ(ds.last_rejected_command_cycle(), 9u);
  EXPECT_EQ(ds.last_rejection_cycle(), 11u);
  EXPECT_EQ(ds.last_command_cycle(), 10u);

  ctl::EndEffectorState e;
  e.X = {0.3, 0.01};
  e.X_dot = {-0.1, 0.2};
  e.q = kin::JointVector::LinSpaced(6, 1.0, 6.0);
  e.qd = kin::JointVector::LinSpaced(6, -1.0, -6.0);
  e.fk_residual = 2e-7;
  msg::EndEffectorState ee;
  sizeFor(6, ee);
  toMsg(svc::Stamp{40, 41}, svc::Estimate{true, &e, 12.5, 3.25}, 4, ee);
  EXPECT_EQ(ee.stamp().cycle(), 40u);
  EXPECT_EQ(ee.stamp().time_ns(), 41);
  EXPECT_TRUE(ee.valid());
  EXPECT_EQ(ee.x(), 0.3);
  EXPECT_EQ(ee.y(), 0.01);
  EXPECT_EQ(ee.vx(), -0.1);
  EXPECT_EQ(ee.vy(), 0.2);
  EXPECT_EQ(ee.theta(), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(ee.theta_dot(), (std::vector<double>{-1, -2, -3, -4, -5, -6}));
  EXPECT_EQ(ee.residual(), 2e-7);
  EXPECT_EQ(ee.sigma_min(), 12.5);
  EXPECT_EQ(ee.condition(), 3.25);
  EXPECT_EQ(ee.rejected_inputs(), 4u);
  toMsg(svc::Stamp{41, 42}, svc::Estimate{false, &e, 0.0, 0.0}, 5, ee);
  EXPECT_FALSE(ee.valid());
  EXPECT_EQ(ee.theta(), std::vector<double>(6, 0.0)) << "no angles from an invalid estimate";

  msg::DriveCommand cmd;
  sizeFor(joints, cmd);
  EXPECT_EQ(cmd.joint(), joints);
  kin::ActuatorVector t(3);
  t << 0.5, -0.25, 1.0;
  toMsg(svc::Stamp{40, 41}, t, cmd);
  EXPECT_EQ(cmd.stamp().cycle(), 40u);
  EXPECT_EQ(cmd.stamp().time_ns(), 41);
  EXPECT_EQ(cmd.torque(), (std::vector<double>{0.5, -0.25, 1.0}));

  svc::ControllerStatusOut cs{{40, 41}, Mode::kRunning, 7, 1e-4, -2e-4, 3e-4, 5e-4, 1000, 3, 2};
  msg::ControllerStatus status;
  toMsg(cs, status);
  EXPECT_EQ(status.stamp().cycle(), 40u);
  EXPECT_EQ(status.mode(), msg::MODE_RUNNING);
  EXPECT_EQ(status.trajectory_id(), 7u);
  EXPECT_EQ(status.error_x(), 1e-4);
  EXPECT_EQ(status.error_y(), -2e-4);
  EXPECT_EQ(status.rms_error(), 3e-4);
  EXPECT_EQ(status.max_error(), 5e-4);
  EXPECT_EQ(status.cycles(), 1000u);
  EXPECT_EQ(status.saturated_cycles(), 3u);
  EXPECT_EQ(status.rejected_inputs(), 2u);

  const std::vector<int> active{0, 2};
  svc::SupervisorStateOut so{55, 8, Mode::kDegraded, active, 3, 4, "drive theta2 faulted"};
  msg::SupervisorState state;
  toMsg(so, state);
  EXPECT_EQ(state.time_ns(), 55);
  EXPECT_EQ(state.sequence_number(), 8u);
  EXPECT_EQ(state.mode(), msg::MODE_DEGRADED);
  EXPECT_EQ(state.active_joints(), active);
  EXPECT_EQ(state.accepted_trajectory(), 3u);
  EXPECT_EQ(state.rejected_trajectory(), 4u);
  EXPECT_EQ(state.reason().to_string(), "drive theta2 faulted");

  msg::SingularityStatus sing;
  toMsg(svc::SingularityOut{{40, 41}, 0.8, 20.0, 1.0, 0.5, true, false}, sing);
  EXPECT_EQ(sing.stamp().cycle(), 40u);
  EXPECT_EQ(sing.sigma_min(), 0.8);
  EXPECT_EQ(sing.condition(), 20.0);
  EXPECT_EQ(sing.sigma_warn(), 1.0);
  EXPECT_EQ(sing.sigma_hold(), 0.5);
  EXPECT_TRUE(sing.warning());
  EXPECT_FALSE(sing.hold());
}

// What the nodes convert every cycle, with the samples sized as the nodes size them.
TEST(Convert, TheCycleConversionsDoNotAllocate) {
  const std::vector<int> joints{0, 1, 2};
  msg::JointState js;
  msg::DriveStatus ds;
  msg::DriveCommand cmd;
  msg::EndEffectorState ee;
  sizeFor(joints, js);
  sizeFor(joints, ds);
  sizeFor(joints, cmd);
  sizeFor(6, ee);
  std::vector<int> faulted;
  faulted.reserve(kin::kMaxJoints);
  std::array<std::uint32_t, kin::kMaxJoints> codes{};
  ctl::EndEffectorState e;
  e.q = kin::JointVector::Zero(6);
  e.qd = kin::JointVector::Zero(6);
  const std::array<double, 3> v{0.1, 0.2, 0.3};
  const std::array<DriveState, 3> st{DriveState::kEnabled, DriveState::kEnabled,
                                     DriveState::kFault};
  const std::array<std::uint32_t, 3> fc{0, 0, 0x5400U};
  kin::ActuatorVector tau = kin::ActuatorVector::Zero(3);
  svc::DriveStatusOut out;
  out.state = st;
  out.fault_code = fc;
  out.message = "enabled by the operator";
  out.last_rejection = "stale";
  msg::ControllerStatus status;
  {  // the guard counts in this binary
    test::AllocationCounter counter;
    std::vector<int> grown;
    grown.assign(kin::kMaxJoints + 1, 1);
    EXPECT_GT(counter.count(), 0);
    faultedJoints(js, grown);
  }
  double sum = 0.0;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      const auto c = static_cast<std::uint64_t>(k);
      toMsg(svc::JointStateOut{{c, 0}, v, v, v, st}, js);
      out.cycle = c;
      toMsg(out, ds);
      const svc::JointSample j = jointSample(js);
      faultedJoints(js, faulted);
      faultCodesByJoint(ds, codes);
      toMsg(svc::Stamp{j.cycle, 0}, svc::Estimate{true, &e, 1.0, 2.0}, 0, ee);
      const svc::ControllerEstimate ce = controllerEstimate(ee);
      const svc::EstimateSample se = estimateSample(ee);
      toMsg(svc::Stamp{ce.cycle, ce.time_ns}, tau, cmd);
      const svc::DriveCommandView dc = driveCommand(cmd);
      toMsg(svc::ControllerStatusOut{{ce.cycle, 0}, Mode::kRunning, 1, 0, 0, 0, 0, c, 0, 0},
            status);
      sum += j.positions[0] + se.theta(0) + dc.torque[0] + static_cast<double>(faulted.size());
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace pkm::dds
