// Every service core's cycle does not allocate (allocation_guard.hpp, as the control step's
// test): the estimator's update, the controller's cycle (each kind, with a trajectory running
// and the actuation switching between the full and the degraded set) and the supervisor's
// handling of estimates, drive faults and peer liveness, in the steady modes; and the wake-up
// the estimator's and the controller's event-driven loop waits on between cycles (its post,
// from the Fast DDS thread, and its wait, on the node's thread). The events
// (mode changes, trajectory requests, a plan's start) may allocate and are done before the
// counting scopes.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "allocation_guard.hpp"
#include "controller_core.hpp"
#include "core_fixtures.hpp"
#include "estimator_core.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/wakeup.hpp"
#include "supervisor_core.hpp"

namespace pkm::svc {
namespace {

const Eigen::Vector2d kHome(0.30, 0.0);

Eigen::Vector2d circleAt(int k) {
  return kHome + 0.01 * Eigen::Vector2d(std::cos(0.02 * k) - 1.0, std::sin(0.02 * k));
}

TEST(ServiceCoresAllocation, EstimatorUpdatesDoNotAllocate) {
  const kin::Geometry g = test::rigGeometry();
  EstimatorCore core(g, ctl::EstimatorConfig{});
  const std::vector<int> joints{0, 1, 2};
  std::vector<std::vector<double>> readings;
  for (int k = 0; k < 200; ++k) {
    const kin::ActuatorVector qa = test::encodersAt(g, circleAt(k));
    readings.emplace_back(qa.data(), qa.data() + qa.size());
  }
  ASSERT_EQ(core.update({1, joints, readings[0]}), EstimatorStatus::kOk);  // the cold start
  int ok = 0;
  {
    test::AllocationCounter counter;
    for (int k = 1; k < 200; ++k) {
      ok += core.update({static_cast<std::uint64_t>(k + 1), joints,
                         readings[static_cast<std::size_t>(k)]}) == EstimatorStatus::kOk;
    }
    ok += core.update({1, joints, readings[0]}) == EstimatorStatus::kRejected;  // old
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_EQ(ok, 200);
}

class ControllerCoreAllocation : public ::testing::TestWithParam<ctl::ControllerKind> {};

TEST_P(ControllerCoreAllocation, CyclesDoNotAllocate) {
  const model::Mechanism m = test::rig();
  ControllerCore core(m, GetParam(), ctl::loadControllerConfig(PKM_RIG_CONFIG, m));
  const std::vector<int> all{0, 1, 2}, d13{0, 2};
  TrajectoryRequest r;
  r.id = 2;
  r.kind = TrajectoryKind::kCircle;
  r.centre = kHome + Eigen::Vector2d(-0.01, 0.0);
  r.radius = 0.01;
  r.frequency = 1.0;
  core.onTrajectory(r);
  kin::ActuatorVector tau;
  std::uint64_t cycle = 0;
  const auto step = [&](int k, Mode mode, std::span<const int> joints) {
    core.supervisorAlive(true);
    core.onSupervisor({mode, 2, joints});
    const ControllerEstimate e{true, circleAt(k), Eigen::Vector2d(0.0, 0.01), ++cycle,
                               static_cast<long long>(cycle) * 1'000'000};
    if (!core.accept(e)) return false;
    const ControllerCycle c = core.cycle(e, tau);
    // In ESTOP: zero torque by the mode; else a torque the controller produced.
    return mode == Mode::kEstop ? c.zero_torque && tau.isZero(0.0)
                                : !c.zero_torque && ctl::producedTorque(c.status);
  };
  ASSERT_TRUE(step(0, Mode::kRunning, all));  // starts the plan: an event
  ASSERT_EQ(core.trajectoryId(), 2u);
  int produced = 0;
  {
    test::AllocationCounter counter;
    for (int k = 1; k < 100; ++k) produced += step(k, Mode::kRunning, all);
    for (int k = 100; k < 150; ++k) produced += step(k, Mode::kDegraded, d13);
    for (int k = 150; k < 200; ++k) produced += step(k, Mode::kHold, all);
    for (int k = 200; k < 210; ++k) produced += step(k, Mode::kEstop, all);
    EXPECT_EQ(counter.count(), 0) << ctl::toString(GetParam());
  }
  EXPECT_EQ(produced, 209);
}

INSTANTIATE_TEST_SUITE_P(AllControllers, ControllerCoreAllocation,
                         ::testing::Values(ctl::ControllerKind::kKinematic,
                                           ctl::ControllerKind::kJointPd,
                                           ctl::ControllerKind::kComputedTorque),
                         test::kindName);

TEST(ServiceCoresAllocation, SupervisorCyclesDoNotAllocateInTheSteadyModes) {
  const model::Mechanism m = test::rig();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  SupervisorCore core(m, SupervisorConfig{}, ctl::TrajectoryLimits{});
  std::vector<EstimateSample> estimates;
  for (int k = 0; k < 100; ++k) estimates.push_back(test::estimateAt(g, circleAt(k)));
  const std::vector<int> none{}, lost{1};
  const std::vector<std::uint32_t> over_current{0x00012310U};  // the drive fault table: DEGRADED
  const auto cycles = [&](std::span<const int> faults) {
    for (const EstimateSample& e : estimates) {
      if (faults.empty()) {
        core.onDriveFaults(faults);
      } else {
        core.onDriveFaults(faults, over_current);
      }
      core.onEstimate(e, test::kAllAlive);
      core.watchPeers(test::kAllAlive);
    }
  };
  cycles(none);  // INIT -> READY: an event
  ASSERT_EQ(core.mode(), Mode::kReady);
  {
    test::AllocationCounter counter;
    cycles(none);
    EXPECT_EQ(counter.count(), 0) << "READY";
  }
  TrajectoryRequest hold;
  hold.id = 1;
  hold.centre = kHome;
  core.onTrajectory(hold);
  ASSERT_EQ(core.mode(), Mode::kRunning) << core.reason();
  {
    test::AllocationCounter counter;
    cycles(none);
    EXPECT_EQ(counter.count(), 0) << "RUNNING";
  }
  core.onDriveFaults(lost);
  ASSERT_EQ(core.mode(), Mode::kDegraded) << core.reason();
  {
    test::AllocationCounter counter;
    cycles(lost);
    EXPECT_EQ(counter.count(), 0) << "DEGRADED";
  }
  core.onOperator(OperatorAction::kHold, 0, test::kAllAlive);
  ASSERT_EQ(core.mode(), Mode::kHold);
  {
    test::AllocationCounter counter;
    cycles(lost);
    EXPECT_EQ(counter.count(), 0) << "HOLD";
  }
  EXPECT_EQ(core.mode(), Mode::kHold);
}

// The nodes' loop around the cores: read the epoch, (drain), wait. The post comes from another
// thread, as from the Fast DDS thread (the counter counts every thread's allocations).
TEST(ServiceCoresAllocation, TheNodesWakeUpDoesNotAllocate) {
  dds::Wakeup wake;
  std::atomic<bool> done{false};
  int woken = 0, timed_out = 0;
  {
    test::AllocationCounter counter;
    std::uint32_t seen = wake.epoch();
    wake.notify();
    woken += wake.waitFor(seen, std::chrono::seconds(5));
    seen = wake.epoch();
    timed_out += !wake.waitFor(seen, std::chrono::milliseconds(1));
    EXPECT_EQ(counter.count(), 0);
  }
  std::thread poster([&] {
    while (!done.load()) wake.notify();
  });
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 1000; ++k) woken += wake.waitFor(wake.epoch(), std::chrono::seconds(5));
    EXPECT_EQ(counter.count(), 0);
  }
  done = true;
  poster.join();
  EXPECT_EQ(woken, 1001);
  EXPECT_EQ(timed_out, 1);
}

}  // namespace
}  // namespace pkm::svc
