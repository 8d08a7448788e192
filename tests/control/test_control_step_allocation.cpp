// One control step (FK update from the last estimate + controller, with the dynamics
// evaluation for computed torque + distribution with preload and limits) does not allocate:
// several cycles inside an allocation-counting scope (allocation_guard.hpp) count zero. The
// guard itself is checked to count deliberate allocations of each kind.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "allocation_guard.hpp"
#include "n_chain_rig.hpp"
#include "pkm/control/control_step.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "test_rig.hpp"

namespace pkm::ctl {
namespace {

TEST(AllocationGuard, CountsDeliberateAllocations) {
  {
    test::AllocationCounter counter;
    void* p = ::operator new(64);
    ::operator delete(p);
    EXPECT_EQ(counter.count(), 1);
  }
  {
    test::AllocationCounter counter;
    std::vector<double> v(100, 1.0);
    EXPECT_GE(counter.count(), 1);
    EXPECT_EQ(v[99], 1.0);
  }
  {
    test::AllocationCounter counter;
    Eigen::VectorXd v = Eigen::VectorXd::Ones(100);  // Eigen allocates with malloc
    EXPECT_GE(counter.count(), 1);
    EXPECT_EQ(v.sum(), 100.0);
  }
  {
    test::AllocationCounter counter;
    void* volatile p = std::malloc(32);
    std::free(p);
    EXPECT_EQ(counter.count(), 1);
  }
  {
    test::AllocationCounter counter;
    kin::ActuatorVector fixed(3);  // fixed capacity: no heap
    fixed.setOnes();
    EXPECT_EQ(counter.count(), 0);
    EXPECT_EQ(fixed.sum(), 3.0);
  }
}

// Encoders of the rig at X, quantised to 20 000 counts.
kin::ActuatorVector encodersAt(const kin::Geometry& g, const Eigen::Vector2d& X) {
  kin::JointVector q;
  kin::inverseKinematics(g, X, g.branch, q);
  kin::ActuatorVector qa;
  kin::selectActuated(g, q, qa);
  const double quantum = 2.0 * 3.141592653589793 / 20000.0;
  for (int i = 0; i < qa.size(); ++i) qa(i) = quantum * std::floor(qa(i) / quantum);
  return qa;
}

// The demo circle with a 50 ms ramp, and the encoder readings of a mechanism that lags it by
// 5 ms over its first 200 cycles, precomputed (the cycles under test read them).
Trajectory rampedCircle() {
  CircleTrajectory::Params cp;
  cp.centre = {0.30, 0.0};
  cp.radius = 0.08;
  cp.frequency = 1.0;
  cp.ramp_time = 0.05;
  return CircleTrajectory(cp);
}

std::vector<kin::ActuatorVector> laggingReadings(const kin::Geometry& g, const Trajectory& tr) {
  std::vector<kin::ActuatorVector> readings;
  for (int k = 0; k < 200; ++k) readings.push_back(encodersAt(g, tr.sample((k - 5) * 1e-3).p));
  return readings;
}

class ControlStepAllocation : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(ControlStepAllocation, CyclesDoNotAllocate) {
  const model::Mechanism m = test::rig();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ControllerConfig cfg;
  cfg.preload.v.resize(3);
  cfg.preload.v << 0.2, -0.1, 0.3;
  cfg.preload.min_torque = 0.1;
  ControlStep step(m, GetParam(), cfg);
  const Trajectory tr = rampedCircle();
  const std::vector<kin::ActuatorVector> readings = laggingReadings(g, tr);
  ASSERT_EQ(step.reset(readings[0], tr.sample(0.0).p), Status::kOk);
  kin::ActuatorVector tau(3);
  TrajectorySample ref;
  long produced = 0;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {
      tr.sample(k * 1e-3, ref);
      produced += producedTorque(step.step(readings[static_cast<std::size_t>(k)], ref, tau));
    }
    // A far reference drives the limits (redistribution / saturation paths).
    ref.p += Eigen::Vector2d(-0.03, 0.03);
    ref.a = {500.0, -500.0};
    for (int k = 0; k < 20; ++k) produced += producedTorque(step.step(readings.back(), ref, tau));
    EXPECT_EQ(counter.count(), 0) << toString(GetParam());
  }
  EXPECT_EQ(produced, 220);
  EXPECT_NE(step.distribution().status, Status::kOk);  // the limits were active at the end
}

std::string kindName(const ::testing::TestParamInfo<ControllerKind>& param) {
  switch (param.param) {
    case ControllerKind::kKinematic:
      return "Kinematic";
    case ControllerKind::kJointPd:
      return "JointPd";
    default:
      return "ComputedTorque";
  }
}

INSTANTIATE_TEST_SUITE_P(AllControllers, ControlStepAllocation,
                         ::testing::Values(ControllerKind::kKinematic, ControllerKind::kJointPd,
                                           ControllerKind::kComputedTorque),
                         kindName);

// Higher redundancy (d = 2: the 4-chain variant, d = 3: a fifth chain), the limits active so
// that the null-space QP (null_space_qp.hpp) runs with a non-trivial active set, and the
// saturation (motion scaling) path: still no allocation.
class HigherRedundancyAllocation
    : public ::testing::TestWithParam<std::tuple<ControllerKind, int>> {};

TEST_P(HigherRedundancyAllocation, CyclesDoNotAllocate) {
  const auto [kind, extra] = GetParam();
  const model::Mechanism m = test::rigWithExtraChains(extra);
  const int nu = static_cast<int>(m.actuated.size());
  ASSERT_EQ(nu, 3 + extra);
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ControllerConfig cfg;
  cfg.preload.v.setLinSpaced(nu, -0.3, 0.4);
  cfg.preload.min_torque = 0.1;
  ControlStep step(m, kind, cfg);
  const Trajectory tr = rampedCircle();
  const std::vector<kin::ActuatorVector> readings = laggingReadings(g, tr);
  ASSERT_EQ(step.reset(readings[0], tr.sample(0.0).p), Status::kOk);
  kin::ActuatorVector tau(nu);
  TrajectorySample ref;
  long produced = 0;
  int solved = 0, saturated = 0, max_active_steps = 0;
  auto tally = [&](Status s) {
    produced += producedTorque(s);
    const DistributionResult& r = step.distribution();
    solved += r.status == Status::kRedistributed && r.iterations > 0;
    saturated += r.status == Status::kSaturated;
    max_active_steps = std::max(max_active_steps, r.iterations);
  };
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {
      tr.sample(k * 1e-3, ref);
      tally(step.step(readings[static_cast<std::size_t>(k)], ref, tau));
    }
    // Far references of growing size: redistribution, then saturation.
    ref.p += Eigen::Vector2d(-0.03, 0.03);
    for (int k = 0; k < 40; ++k) {
      ref.a = Eigen::Vector2d(100.0, -100.0) * (1.0 + k);
      tally(step.step(readings.back(), ref, tau));
    }
    EXPECT_EQ(counter.count(), 0) << toString(kind) << " nu " << nu;
  }
  EXPECT_EQ(produced, 240);
  EXPECT_GT(solved, 0) << "the QP never ran with an active limit";
  EXPECT_GT(saturated, 0) << "the scaling path never ran";
  EXPECT_GE(max_active_steps, 2);
}

std::string redundancyName(const ::testing::TestParamInfo<std::tuple<ControllerKind, int>>& param) {
  const ControllerKind k = std::get<0>(param.param);
  return kindName(::testing::TestParamInfo<ControllerKind>(k, 0)) + "_d" +
         std::to_string(std::get<1>(param.param) + 1);
}

INSTANTIATE_TEST_SUITE_P(FourAndFiveChains, HigherRedundancyAllocation,
                         ::testing::Combine(::testing::Values(ControllerKind::kKinematic,
                                                              ControllerKind::kJointPd,
                                                              ControllerKind::kComputedTorque),
                                            ::testing::Values(1, 2)),
                         redundancyName);

}  // namespace
}  // namespace pkm::ctl
