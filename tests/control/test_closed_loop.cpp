// Closed loop against the simulated plant (pkm::sim): the paper's Fig. 11 claim on the rig
// (computed torque tracks the demo circle far better than the kinematic controller at the
// same bandwidth class), determinism with a fixed seed, admission of the trajectory, and the
// stiffness modes used to match the bandwidths.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "n_chain_rig.hpp"
#include "pkm/control/closed_loop.hpp"
#include "pkm/control/control_step.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/control/stiffness_bandwidth.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "test_rig.hpp"

namespace pkm::ctl {
namespace {

Trajectory demoCircle(double frequency, double duration) {
  CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.08;
  p.frequency = frequency;
  p.ramp_time = 0.5;
  p.duration = duration;
  return CircleTrajectory(p);
}

long failedCycles(const ClosedLoopResult& r) {
  return r.cycles - r.status_counts[static_cast<int>(Status::kOk)] -
         r.status_counts[static_cast<int>(Status::kRedistributed)] -
         r.status_counts[static_cast<int>(Status::kSaturated)];
}

TEST(ClosedLoop, ComputedTorqueTracksFiveTimesBetterThanKinematic) {
  // Paper Fig. 11 on the rig: the gains of the rig's configuration (same bandwidth class,
  // controller_config.hpp), quantised encoders, one cycle of latency, seed 1.
  const model::Mechanism m = test::rig();
  const ControllerConfig cfg = loadControllerConfig(PKM_RIG_CONFIG, m);
  ClosedLoopOptions opt;
  opt.duration = 3.0;
  opt.seed = 1;
  for (double f : {1.0, 2.0}) {
    const Trajectory tr = demoCircle(f, opt.duration);
    const ClosedLoopResult kin_r = runClosedLoop(m, ControllerKind::kKinematic, cfg, tr, opt);
    const ClosedLoopResult ct_r = runClosedLoop(m, ControllerKind::kComputedTorque, cfg, tr, opt);
    for (const auto* r : {&kin_r, &ct_r}) {
      EXPECT_EQ(r->plant_status, kin::Status::kOk);
      EXPECT_EQ(r->cycles, 3000);
      EXPECT_EQ(failedCycles(*r), 0);
      for (double p : r->peak_torque) EXPECT_LE(p, 5.0);  // the drives' limits
    }
    EXPECT_LE(5.0 * ct_r.rms_error, kin_r.rms_error)
        << "f = " << f << " Hz: computed torque " << ct_r.rms_error << " m, kinematic "
        << kin_r.rms_error << " m";
    // The trace agrees with the summary.
    double sum = 0.0;
    for (const auto& c : ct_r.trace) sum += c.error * c.error;
    EXPECT_NEAR(std::sqrt(sum / 3000.0), ct_r.rms_error, 1e-15);
  }
}

// Fig. 11 against MuJoCo built from the same config (a plant the controller's model was not
// derived from), with the controller's model off by -10 % and +10 % in every mass and inertia
// (controller.model_scale): computed torque still tracks at least 5x better than kinematic.
TEST(ClosedLoop, ComputedTorqueStaysFiveTimesBetterOnMujocoWithModelError) {
  const model::Mechanism m = test::rig();
  const ControllerConfig exact = loadControllerConfig(PKM_RIG_CONFIG, m);
  ClosedLoopOptions opt;
  opt.duration = 3.0;
  opt.seed = 1;
  opt.plant = sim::PlantKind::kMujoco;
  opt.record_trace = false;
  for (double f : {1.0, 2.0}) {
    const Trajectory tr = demoCircle(f, opt.duration);
    const ClosedLoopResult kin_r = runClosedLoop(m, ControllerKind::kKinematic, exact, tr, opt);
    EXPECT_EQ(kin_r.plant_status, kin::Status::kOk);
    for (double scale : {0.9, 1.0, 1.1}) {
      ControllerConfig cfg = exact;
      cfg.model_scale = {scale, scale};
      const ClosedLoopResult ct_r = runClosedLoop(m, ControllerKind::kComputedTorque, cfg, tr, opt);
      EXPECT_EQ(ct_r.plant_status, kin::Status::kOk);
      EXPECT_EQ(ct_r.cycles, 3000);
      EXPECT_EQ(failedCycles(ct_r), 0);
      EXPECT_LE(5.0 * ct_r.rms_error, kin_r.rms_error)
          << "f = " << f << " Hz, model x" << scale << ": computed torque " << ct_r.rms_error
          << " m, kinematic " << kin_r.rms_error << " m";
      std::printf("  f = %.0f Hz, model x%.1f: kinematic %.3f mm, computed torque %.3f mm\n", f,
                  scale, kin_r.rms_error * 1e3, ct_r.rms_error * 1e3);
    }
  }
}

// The scale reaches the computed-torque law's model only: its torque is linear in the
// inertial parameters (tau = M (a + K e) + C v with M, C linear in them, no friction
// feedforward, no preload, no limit active), so scaling every mass and inertia by s scales
// the torque by s; the kinematic law has no model and does not change.
TEST(ClosedLoop, ModelScaleScalesTheComputedTorqueModelOnly) {
  const model::Mechanism m = test::rig();
  ControllerConfig cfg = loadControllerConfig(PKM_RIG_CONFIG, m);
  ControllerConfig scaled = cfg;
  scaled.model_scale = {1.1, 1.1};
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  const Eigen::Vector2d X(0.31, 0.02);
  kin::JointVector q;
  ASSERT_EQ(kin::inverseKinematics(g, X, g.branch, q), kin::Status::kOk);
  kin::ActuatorVector qa(3);
  for (int k = 0; k < 3; ++k) qa(k) = q(g.actuated[static_cast<std::size_t>(k)]);
  TrajectorySample ref;
  ref.p = {0.312, 0.019};
  ref.v = {0.1, -0.05};
  ref.a = {0.5, 0.8};
  for (ControllerKind kind : {ControllerKind::kComputedTorque, ControllerKind::kKinematic}) {
    ControlStep a(m, kind, cfg), b(m, kind, scaled);
    ASSERT_EQ(a.reset(qa, X), Status::kOk);
    ASSERT_EQ(b.reset(qa, X), Status::kOk);
    kin::ActuatorVector ta, tb;
    ASSERT_EQ(a.step(qa, ref, ta), Status::kOk);
    ASSERT_EQ(b.step(qa, ref, tb), Status::kOk);
    ASSERT_GT(ta.norm(), 1e-3);
    const double s = kind == ControllerKind::kComputedTorque ? 1.1 : 1.0;
    EXPECT_LT((tb - s * ta).norm(), 1e-12 * ta.norm()) << toString(kind);
  }
}

TEST(ClosedLoop, HoldsAPointWithinQuantisation) {
  // At rest every controller settles: the remaining error comes from the encoder quantum
  // (2 pi / 20000 rad, ~5e-5 m through G~) and the Coulomb friction against the stiffness.
  const model::Mechanism m = test::rig();
  ClosedLoopOptions opt;
  opt.duration = 1.0;
  for (ControllerKind k :
       {ControllerKind::kKinematic, ControllerKind::kJointPd, ControllerKind::kComputedTorque}) {
    const ClosedLoopResult r =
        runClosedLoop(m, k, ControllerConfig{}, HoldTrajectory({0.32, 0.02}), opt);
    EXPECT_EQ(r.plant_status, kin::Status::kOk);
    EXPECT_LT(r.max_error, 2e-4) << toString(k);
    EXPECT_LT(r.trace.back().error, 1e-4) << toString(k);
  }
}

TEST(ClosedLoop, IsDeterministicForAFixedSeed) {
  const model::Mechanism m = test::rig();
  ClosedLoopOptions opt;
  opt.duration = 1.0;
  opt.encoder_noise = 2e-4;
  const Trajectory tr = demoCircle(1.0, 1.0);
  opt.seed = 7;
  const ClosedLoopResult a = runClosedLoop(m, ControllerKind::kComputedTorque, {}, tr, opt);
  const ClosedLoopResult b = runClosedLoop(m, ControllerKind::kComputedTorque, {}, tr, opt);
  opt.seed = 8;
  const ClosedLoopResult c = runClosedLoop(m, ControllerKind::kComputedTorque, {}, tr, opt);
  EXPECT_EQ(a.rms_error, b.rms_error);
  EXPECT_EQ(a.trace.back().X, b.trace.back().X);
  EXPECT_NE(a.rms_error, c.rms_error);
}

TEST(ClosedLoop, RejectsATrajectoryOutsideTheWorkspace) {
  const model::Mechanism m = test::rig();
  CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.25;  // leaves the reach of chains 2 and 3
  p.frequency = 1.0;
  p.duration = 2.0;
  try {
    runClosedLoop(m, ControllerKind::kKinematic, {}, CircleTrajectory(p));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory rejected"), std::string::npos) << e.what();
  }
}

// d = 2 and 3 (the 4-chain variant and a fifth chain): with the drive limits at 1 N m and a
// preload vector of +/-2.5 N m the null-space QP redistributes in (nearly) every cycle; the
// null component moves nothing (eq. 2), so the path is that of the run without preload up to
// the preload's leak through the one-cycle latency (G changes while the torque is held) and
// the encoder quantisation: a few micrometres.
TEST(ClosedLoop, RedistributionAtHigherRedundancyKeepsThePath) {
  CircleTrajectory::Params cp;
  cp.centre = {0.30, 0.0};
  cp.radius = 0.05;
  cp.frequency = 1.0;
  cp.ramp_time = 0.5;
  const Trajectory tr = CircleTrajectory(cp);
  ClosedLoopOptions o;
  o.duration = 2.0;
  for (int extra : {1, 2}) {
    model::Mechanism m = test::rigWithExtraChains(extra);
    for (model::Drive& d : m.drives) d.torque_limit = 1.0;
    const int nu = 3 + extra;
    ControllerConfig plain, preloaded;
    preloaded.preload.v.resize(nu);
    for (int i = 0; i < nu; ++i) preloaded.preload.v(i) = (i % 2 == 0) ? 2.5 : -2.5;
    const ClosedLoopResult a = runClosedLoop(m, ControllerKind::kComputedTorque, plain, tr, o);
    const ClosedLoopResult b = runClosedLoop(m, ControllerKind::kComputedTorque, preloaded, tr, o);
    ASSERT_EQ(a.trace.size(), b.trace.size());
    const auto red = static_cast<std::size_t>(Status::kRedistributed);
    const auto sat = static_cast<std::size_t>(Status::kSaturated);
    EXPECT_EQ(a.status_counts[red] + a.status_counts[sat], 0) << "nu " << nu;
    EXPECT_GT(b.status_counts[red], 9 * b.cycles / 10) << "nu " << nu;
    EXPECT_EQ(b.status_counts[sat], 0) << "nu " << nu;
    double diff = 0.0;
    for (std::size_t k = 0; k < a.trace.size(); ++k) {
      diff = std::max(diff, (a.trace[k].X - b.trace[k].X).norm());
      for (int i = 0; i < nu; ++i) {
        ASSERT_LE(std::fabs(b.trace[k].tau[static_cast<std::size_t>(i)]), 1.0 + 1e-12);
      }
    }
    EXPECT_LT(diff, 5e-5) << "nu " << nu;
    EXPECT_NEAR(b.rms_error, a.rms_error, 0.05 * a.rms_error) << "nu " << nu;
    EXPECT_LT(a.rms_error, 2e-4) << "nu " << nu;
  }
}

TEST(StiffnessModes, RayleighQuotientsFromEnergies) {
  // omega^2 = (v^T H v) / (2 T(v)) for each mode shape v, with H the Hessian of the joint
  // spring energy V(X) = k/2 |theta_a(X) - theta_a(X0)|^2 by finite differences of the IK,
  // and T the kinetic energy of Theta_d = J v from the dynamics library.
  const model::Mechanism m = test::rig();
  const dyn::InertialModel model = dyn::InertialModel::fromMechanism(m);
  const kin::Geometry& g = model.geometry;
  const double k = 100.0;
  for (const Eigen::Vector2d& X0 :
       {Eigen::Vector2d(0.30, 0.0), Eigen::Vector2d(0.36, 0.05), Eigen::Vector2d(0.25, -0.06)}) {
    const StiffnessModes modes = stiffnessModes(model, X0, k);
    EXPECT_LE(modes.omega(0), modes.omega(1));
    auto qa = [&](const Eigen::Vector2d& X) {
      kin::JointVector q;
      kin::inverseKinematics(g, X, g.branch, q);
      kin::ActuatorVector a;
      kin::selectActuated(g, q, a);
      return a;
    };
    const kin::ActuatorVector qa0 = qa(X0);
    auto V = [&](const Eigen::Vector2d& X) { return 0.5 * k * (qa(X) - qa0).squaredNorm(); };
    const double h = 1e-5;
    Eigen::Matrix2d H;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        const Eigen::Vector2d di = h * Eigen::Vector2d::Unit(i);
        const Eigen::Vector2d dj = h * Eigen::Vector2d::Unit(j);
        H(i, j) =
            (V(X0 + di + dj) - V(X0 + di - dj) - V(X0 - di + dj) + V(X0 - di - dj)) / (4 * h * h);
      }
    }
    kin::JointVector q;
    kin::inverseKinematics(g, X0, g.branch, q);
    dyn::DynamicsState d;
    kin::JointVector zero = kin::JointVector::Zero(6);
    ASSERT_EQ(dyn::evaluate(model, q, zero, d), kin::Status::kOk);
    kin::VelocityMap J;
    kin::velocityMap(g, q, J);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d v = modes.shapes.col(i);
      const kin::JointVector qd = J * v;
      const double T = dyn::kineticEnergy(d, qd);
      EXPECT_NEAR(v.dot(H * v) / (2.0 * T), modes.omega(i) * modes.omega(i),
                  1e-4 * modes.omega(i) * modes.omega(i));
    }
  }
}

}  // namespace
}  // namespace pkm::ctl
