// The MuJoCo plant against the project's own plant (what `pkm simulate` runs): two independent
// formulations of the same mechanism (MuJoCo's open trees with soft loop-closing equality
// constraints vs the paper's ambient constrained dynamics, eq. 10-13) must trace the same
// open-loop paths. Paths, not accelerations: MuJoCo's constraints are soft, so its
// instantaneous accelerations differ while the paths agree.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "pkm/kinematics/closure.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/sim/mujoco_plant.hpp"
#include "pkm/sim/plant.hpp"
#include "test_rig.hpp"

namespace pkm::sim {
namespace {

using kin::Status;

model::Mechanism verticalRig() {
  model::Mechanism m = test::rig();
  m.gravity = {0.0, -9.81};
  return m;
}

// A torque profile: a different sinusoid on each drive (N m), well inside the 5 N m limits.
kin::ActuatorVector profile(double t, int nu = 3) {
  kin::ActuatorVector tau(nu);
  tau.setZero();
  tau(0) = 0.4 * std::sin(2.0 * 3.0 * t);
  tau(1) = -0.3 * std::cos(2.0 * 5.0 * t + 0.3);
  tau(2) = 0.25 * std::sin(2.0 * 7.0 * t + 1.0);
  if (nu > 3) tau(3) = 0.2 * std::cos(2.0 * 4.0 * t - 0.5);
  return tau;
}

struct PathDeviation {
  double x = 0.0;        ///< max |X_mujoco - X_model| over the path, m
  double q = 0.0;        ///< max |Theta_mujoco - Theta_model|, rad
  double xd = 0.0;       ///< max |X_d_mujoco - X_d_model|, m/s
  double closure = 0.0;  ///< max closure error of the MuJoCo plant, m
  double travel = 0.0;   ///< max |X - X_0| of the model plant (the motion is not trivial), m
};

// Both plants from the same end-effector state, the same held torques, `periods` periods of 1 ms.
PathDeviation comparePaths(const model::Mechanism& m, const PlantOptions& o,
                           const Eigen::Vector2d& X0, const Eigen::Vector2d& V0, int periods,
                           bool torques) {
  Plant model_plant;
  model_plant.configure(m, o);
  MujocoPlant mj;
  mj.configure(m, o);
  EXPECT_EQ(model_plant.reset(X0, V0), Status::kOk);
  EXPECT_EQ(mj.reset(X0, V0), Status::kOk);
  PathDeviation d;
  for (int k = 0; k < periods; ++k) {
    const int nu = static_cast<int>(m.actuated.size());
    const kin::ActuatorVector tau =
        torques ? profile(k * o.period, nu) : kin::ActuatorVector::Zero(nu).eval();
    EXPECT_EQ(model_plant.step(tau), Status::kOk);
    EXPECT_EQ(mj.step(tau), Status::kOk);
    const PlantState& a = model_plant.state();
    const PlantState& b = mj.state();
    d.x = std::max(d.x, (a.X - b.X).norm());
    d.q = std::max(d.q, (a.q - b.q).cwiseAbs().maxCoeff());
    d.xd = std::max(d.xd, (a.X_d - b.X_d).norm());
    d.closure = std::max(d.closure, b.closure_error);
    d.travel = std::max(d.travel, (a.X - X0).norm());
  }
  std::printf(
      "  path deviation: X %.3g m, Theta %.3g rad, X_d %.3g m/s, closure %.3g m, "
      "travel %.3g m\n",
      d.x, d.q, d.xd, d.closure, d.travel);
  return d;
}

TEST(MujocoPlant, StartsOnTheClosedConfigurationOfTheProjectsIk) {
  const model::Mechanism m = test::rig();
  MujocoPlant mj;
  mj.configure(m);
  EXPECT_EQ(mj.stepsPerPeriod(), 10);
  const Eigen::Vector2d X0(0.30, 0.02), V0(0.2, -0.1);
  ASSERT_EQ(mj.reset(X0, V0), Status::kOk);
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  kin::JointVector q;
  ASSERT_EQ(kin::inverseKinematics(g, X0, g.branch, q), Status::kOk);
  // MuJoCo's own forward kinematics (its site at chain 1's tip) puts the tip at X0, and every
  // chain's tip there: the loop starts closed.
  EXPECT_LT((mj.state().X - X0).norm(), 1e-12);
  EXPECT_LT(mj.state().closure_error, 1e-12);
  EXPECT_LT((mj.state().q - q).cwiseAbs().maxCoeff(), 1e-12);
  // Its site Jacobian gives back the start velocity.
  EXPECT_LT((mj.state().X_d - V0).norm(), 1e-12);
  EXPECT_TRUE(mj.state().branch == g.branch);
}

TEST(MujocoPlant, KineticEnergyAgreesWithTheModelAtTheStart) {
  // 1/2 Theta_d^T M Theta_d of the project's model (rotor inertia in M) vs MuJoCo's energy
  // (armature in its M): the same inertial parameters, two formulations.
  for (const model::Mechanism& m : {test::rig(), verticalRig()}) {
    Plant a;
    a.configure(m);
    MujocoPlant b;
    b.configure(m);
    ASSERT_EQ(a.reset({0.28, -0.03}, {0.3, 0.2}), Status::kOk);
    ASSERT_EQ(b.reset({0.28, -0.03}, {0.3, 0.2}), Status::kOk);
    EXPECT_NEAR(a.state().kinetic_energy, b.state().kinetic_energy,
                1e-12 * a.state().kinetic_energy);
    EXPECT_GT(a.state().kinetic_energy, 1e-3);
  }
}

// Measured here (MujocoOptions defaults: RK4, 0.1 ms, solref 0.2 ms; the model plant with
// pkm simulate's defaults, 4 RK4 substeps and projection), the bounds below about 2-3x that:
//   free motion, horizontal rig, 0.5 s:                 X 1.2e-7 m, closure 8e-8 m
//   free motion, vertical rig (gravity), 0.3 s:         X 2.8e-5 m, closure 1.2e-5 m
//   torque profile, no friction, 1 s:                   X 2.2e-6 m
//   torque profile, viscous friction, 1 s:              X 1.2e-6 m
//   torque profile, viscous + Coulomb friction, 0.3 s:  X 7.8e-7 m; 1 s: X 6.3e-5 m (the two
//     Coulomb models, MuJoCo's dry-friction constraint and Plant's tanh(v / 1e-3 rad/s),
//     part where the profile reverses the joints)
TEST(MujocoPlant, FreeMotionFollowsTheModelsPath) {
  PlantOptions o;
  o.friction = false;
  PathDeviation d = comparePaths(test::rig(), o, {0.30, 0.02}, {0.25, -0.15}, 500, false);
  EXPECT_GT(d.travel, 0.05);
  EXPECT_LT(d.x, 3e-7);
  EXPECT_LT(d.q, 4e-6);
  EXPECT_LT(d.closure, 2e-7);
  // Under gravity the rig falls through the workspace at up to ~2 m/s; the loop is held
  // open wider there (the dropped J_dot v term grows with v^2).
  d = comparePaths(verticalRig(), o, {0.30, 0.02}, {0.25, -0.15}, 300, false);
  EXPECT_GT(d.travel, 0.1);
  EXPECT_LT(d.x, 8e-5);
  EXPECT_LT(d.closure, 3e-5);
}

TEST(MujocoPlant, DrivenMotionFollowsTheModelsPath) {
  // A torque profile from a moving start on the (horizontal) rig.
  PlantOptions o;
  o.friction = false;
  PathDeviation d = comparePaths(test::rig(), o, {0.30, 0.02}, {0.2, 0.1}, 1000, true);
  EXPECT_GT(d.travel, 0.1);
  EXPECT_LT(d.x, 6e-6);
  EXPECT_LT(d.closure, 1.5e-6);
  // Viscous friction only: MuJoCo's joint damping and Plant's -b v are the same law.
  model::Mechanism viscous = test::rig();
  for (model::Drive& dr : viscous.drives) dr.coulomb_friction = 0.0;
  o.friction = true;
  d = comparePaths(viscous, o, {0.30, 0.02}, {0.2, 0.1}, 1000, true);
  EXPECT_GT(d.travel, 0.1);
  EXPECT_LT(d.x, 4e-6);
  // The drives' full friction, viscous and Coulomb.
  d = comparePaths(test::rig(), o, {0.30, 0.02}, {0.2, 0.1}, 300, true);
  EXPECT_GT(d.travel, 0.05);
  EXPECT_LT(d.x, 3e-6);
  d = comparePaths(test::rig(), o, {0.30, 0.02}, {0.2, 0.1}, 1000, true);
  EXPECT_LT(d.x, 2e-4);
}

TEST(MujocoPlant, TheFourChainVariantFollowsTheModelsPath) {
  // Two degrees of redundancy: three loop closures, four motors.
  const model::Mechanism m = model::loadMechanism(PKM_FOUR_CHAIN_CONFIG);
  ASSERT_EQ(m.numChains(), 4);
  PlantOptions o;
  o.friction = false;
  PathDeviation d = comparePaths(m, o, {0.30, 0.02}, {0.2, 0.1}, 1000, true);
  EXPECT_GT(d.travel, 0.05);
  EXPECT_LT(d.x, 6e-6);
  EXPECT_LT(d.closure, 1.5e-6);
}

TEST(MujocoPlant, PathDeviationShrinksWithTheConstraintTimeConstantSquared) {
  // What is left between the two plants is MuJoCo's softness, not a modelling difference:
  // halving the time step and the time constant cuts the deviation about fourfold.
  PlantOptions coarse, fine;
  coarse.friction = fine.friction = false;
  fine.mujoco.timestep = 5e-5;
  fine.mujoco.solref_timeconst = 1e-4;
  const PathDeviation a = comparePaths(test::rig(), coarse, {0.30, 0.02}, {0.2, 0.1}, 500, true);
  const PathDeviation b = comparePaths(test::rig(), fine, {0.30, 0.02}, {0.2, 0.1}, 500, true);
  EXPECT_GT(a.x / b.x, 3.0);
  EXPECT_LT(a.x / b.x, 5.5);
  EXPECT_GT(a.closure / b.closure, 3.0);
}

TEST(MujocoPlant, ClampsTorquesToTheDriveLimits) {
  MujocoPlant mj;
  mj.configure(test::rig());
  ASSERT_EQ(mj.reset({0.30, 0.0}, {0.0, 0.0}), Status::kOk);
  kin::ActuatorVector tau(3);
  tau << 9.0, -7.0, 1.0;
  ASSERT_EQ(mj.step(tau), Status::kOk);
  EXPECT_TRUE(mj.state().saturated);
  EXPECT_DOUBLE_EQ(mj.state().tau_applied(0), 5.0);
  EXPECT_DOUBLE_EQ(mj.state().tau_applied(1), -5.0);
  EXPECT_DOUBLE_EQ(mj.state().tau_applied(2), 1.0);
  // The same motion as the clamped command itself.
  MujocoPlant ref;
  ref.configure(test::rig());
  ASSERT_EQ(ref.reset({0.30, 0.0}, {0.0, 0.0}), Status::kOk);
  tau << 5.0, -5.0, 1.0;
  ASSERT_EQ(ref.step(tau), Status::kOk);
  EXPECT_FALSE(ref.state().saturated);
  EXPECT_EQ(ref.state().X, mj.state().X);
}

TEST(MujocoPlant, EncoderReadingsAreWholeCounts) {
  MujocoPlant mj;
  mj.configure(test::rig());
  ASSERT_EQ(mj.reset({0.30, 0.02}, {0.2, 0.1}), Status::kOk);
  kin::ActuatorVector tau = kin::ActuatorVector::Zero(3), qa;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(mj.step(tau), Status::kOk);
  mj.readEncoders(qa);
  const double quantum = 2.0 * 3.141592653589793 / 20000.0;
  for (int k = 0; k < 3; ++k) {
    const double counts = qa(k) / quantum;
    EXPECT_NEAR(counts, std::round(counts), 1e-6);
    EXPECT_LE(std::fabs(qa(k) - mj.state().q(k)), quantum);
  }
}

TEST(MujocoPlant, RejectsBadCommandsAndMechanisms) {
  MujocoPlant mj;
  kin::ActuatorVector tau = kin::ActuatorVector::Zero(3);
  EXPECT_EQ(mj.reset({0.3, 0.0}, {0.0, 0.0}), Status::kInvalidInput);  // not configured
  mj.configure(test::rig());
  EXPECT_EQ(mj.step(tau), Status::kInvalidInput);  // no reset
  ASSERT_EQ(mj.reset({0.3, 0.0}, {0.0, 0.0}), Status::kOk);
  EXPECT_EQ(mj.step(kin::ActuatorVector::Zero(2)), Status::kInvalidInput);
  tau(1) = std::nan("");
  EXPECT_EQ(mj.step(tau), Status::kInvalidInput);
  EXPECT_EQ(mj.reset({3.0, 0.0}, {0.0, 0.0}), Status::kUnreachable);
  // An actuated elbow (torque on the absolute phi) is not expressible as a hinge motor.
  model::Mechanism elbow = test::rig();
  elbow.actuated = {0, 1, 3};
  elbow.drives.clear();
  EXPECT_THROW(mj.configure(elbow), std::invalid_argument);
  // A period that is not a whole number of MuJoCo steps.
  PlantOptions o;
  o.period = 1.05e-3;
  EXPECT_THROW(mj.configure(test::rig(), o), std::invalid_argument);
}

TEST(MujocoPlant, AFailedStepLeavesTheStateAtTheStartOfThePeriod) {
  // Absurd torques without limits: MuJoCo's acceleration overflows (it resets mjData) or it
  // refuses the control; the plant reports it and puts the state back, every time.
  PlantOptions o;
  o.torque_limits = false;
  MujocoPlant mj;
  mj.configure(test::rig(), o);
  ASSERT_EQ(mj.reset({0.30, 0.02}, {0.2, 0.1}), Status::kOk);
  kin::ActuatorVector tau(3);
  tau << 0.1, 0.0, -0.1;
  ASSERT_EQ(mj.step(tau), Status::kOk);
  const PlantState before = mj.state();
  kin::ActuatorVector huge(3), overflow(3);
  huge << 1e9, -1e9, 1e9;            // accelerations beyond MuJoCo's 1e10
  overflow << 1e300, -1e300, 1e300;  // a control beyond 1e10, which MuJoCo would zero
  for (int attempt = 0; attempt < 4; ++attempt) {
    EXPECT_EQ(mj.step(attempt % 2 == 0 ? huge : overflow), Status::kSingular)
        << "attempt " << attempt;
    EXPECT_EQ(mj.state().cycle, before.cycle);
    EXPECT_EQ(mj.state().q, before.q);
    EXPECT_EQ(mj.state().X, before.X);
  }
  // And it goes on from there as if the failed periods had not happened.
  MujocoPlant ref;
  ref.configure(test::rig(), o);
  ASSERT_EQ(ref.reset({0.30, 0.02}, {0.2, 0.1}), Status::kOk);
  ASSERT_EQ(ref.step(tau), Status::kOk);
  ASSERT_EQ(ref.step(tau), Status::kOk);
  ASSERT_EQ(mj.step(tau), Status::kOk);
  EXPECT_LT((mj.state().X - ref.state().X).norm(), 1e-12);
}

TEST(MujocoPlant, MakePlantPicksTheBackend) {
  EXPECT_EQ(parsePlantKind("model"), PlantKind::kModel);
  EXPECT_EQ(parsePlantKind("mujoco"), PlantKind::kMujoco);
  EXPECT_THROW(parsePlantKind("bullet"), std::invalid_argument);
  const auto a = makePlant(PlantKind::kModel, test::rig(), {});
  const auto b = makePlant(PlantKind::kMujoco, test::rig(), {});
  EXPECT_NE(dynamic_cast<Plant*>(a.get()), nullptr);
  EXPECT_NE(dynamic_cast<MujocoPlant*>(b.get()), nullptr);
}

TEST(MujocoPlant, StepDoesNotAllocate) {
#if !PKM_ALLOCATION_COUNTER
  GTEST_SKIP() << "allocation counting is unavailable under AddressSanitizer";
#else
  PlantOptions o;
  o.encoders.noise_stddev = 1e-4;
  MujocoPlant mj;
  mj.configure(verticalRig(), o);
  ASSERT_EQ(mj.reset({0.30, 0.02}, {0.2, 0.1}), Status::kOk);
  kin::ActuatorVector tau(3), reading;
  tau << 0.2, -0.1, 0.3;
  long allocations = 0;
  {
    const test::AllocationCounter counter;
    for (int k = 0; k < 20; ++k) {
      (void)mj.step(tau);
      mj.readEncoders(reading);
    }
    (void)mj.reset({0.31, 0.0}, {0.0, 0.0});
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  // The counter works: an allocation is seen.
  long seen = 0;
  {
    const test::AllocationCounter counter;
    std::vector<double>* volatile v = new std::vector<double>(100);
    seen = counter.count();
    delete v;
  }
  EXPECT_GE(seen, 1);
#endif
}

}  // namespace
}  // namespace pkm::sim
