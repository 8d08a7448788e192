// The modified computed-torque controller (paper eq. 15-16) and the internal-force preload
// (eq. 4, 14): the controller's O(N) G~^T J^T (M Theta_dd_cmd + C + N) against the paper's
// minimal-norm solution of P_w1 tau_a = tau~ (P_w from dyn::evaluate); the closed-loop acceleration
// through the constrained forward dynamics (eq. 10-12) against the commanded one; the
// preload's invisibility to the motion.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <Eigen/QR>

#include "n_chain_rig.hpp"
#include "pkm/control/computed_torque_controller.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "test_rig.hpp"

namespace pkm::ctl {
namespace {

// The rig, optionally standing vertically (gravity in the plane) so that N is exercised.
model::Mechanism rigWithGravity(bool gravity) {
  model::Mechanism m = test::rig();
  if (gravity) m.gravity = {0.0, -9.81};
  return m;
}

// X_dd of chain `c`'s tip from Theta, Theta_d, Theta_dd, written out from
// X = A_c + l2 e(theta_c) + l1 e(phi_c) (independent of J and J_dot).
Eigen::Vector2d tipAcceleration(const kin::Geometry& g, int c, const kin::JointVector& q,
                                const kin::JointVector& qd, const kin::JointVector& qdd) {
  const auto k = static_cast<std::size_t>(c);
  auto term = [](double l, double a, double ad, double add) {
    const Eigen::Vector2d e(std::cos(a), std::sin(a));
    const Eigen::Vector2d ep(-std::sin(a), std::cos(a));
    return Eigen::Vector2d(l * (add * ep - ad * ad * e));
  };
  return term(g.l2[k], q(g.theta(c)), qd(g.theta(c)), qdd(g.theta(c))) +
         term(g.l1[k], q(g.phi(c)), qd(g.phi(c)), qdd(g.phi(c)));
}

struct Case {
  EndEffectorState s;
  TrajectorySample ref;
};

Case randomCase(const kin::Geometry& g, test::WorkspaceSampler& sampler) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  Eigen::Vector2d X;
  kin::JointVector q;
  if (!sampler.next(g.branch, X, q)) std::abort();
  const Eigen::Vector2d Xd(0.8 * u(sampler.rng()), 0.8 * u(sampler.rng()));
  if (exactState(g, X, Xd, c.s) != Status::kOk) std::abort();
  c.ref.p = X + Eigen::Vector2d(0.01 * u(sampler.rng()), 0.01 * u(sampler.rng()));
  c.ref.v = Xd + Eigen::Vector2d(0.1 * u(sampler.rng()), 0.1 * u(sampler.rng()));
  c.ref.a = Eigen::Vector2d(20.0 * u(sampler.rng()), 20.0 * u(sampler.rng()));
  return c;
}

TEST(MinimalNormSolve, MatchesThePseudoInverseOnRankTwoSystems) {
  std::mt19937 rng(8);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int c = 0; c < 200; ++c) {
    const int n = 4 + c % 5;
    const int nu = 3 + c % 3;
    // P = L R^T with L n x 2, R nu x 2: rank 2; b in its range.
    Eigen::MatrixXd Lm(n, 2), Rm(nu, 2);
    for (int i = 0; i < n; ++i) Lm.row(i) << nd(rng), nd(rng);
    for (int i = 0; i < nu; ++i) Rm.row(i) << nd(rng), nd(rng);
    const Eigen::MatrixXd P = Lm * Rm.transpose();
    const Eigen::VectorXd b = P * Eigen::VectorXd::NullaryExpr(nu, [&] { return nd(rng); });
    PwColumns Pb = P;
    dyn::JointVector bb = b;
    kin::ActuatorVector x;
    ASSERT_TRUE(minimalNormSolve(Pb, bb, x));
    const Eigen::VectorXd expected = P.completeOrthogonalDecomposition().pseudoInverse() * b;
    EXPECT_LT((Eigen::VectorXd(x) - expected).norm(), 1e-10 * (1.0 + expected.norm())) << c;
  }
  // Rank 1 is reported.
  PwColumns P1 =
      Eigen::MatrixXd(Eigen::VectorXd::LinSpaced(6, 1, 6) * Eigen::RowVector3d(1.0, -2.0, 0.5));
  kin::ActuatorVector x;
  EXPECT_FALSE(minimalNormSolve(P1, dyn::JointVector(Eigen::VectorXd::Ones(6)), x));
}

// The paper's own form of eq. (15), written out here from dyn::evaluate: tau~ = P_w (M
// Theta_dd_cmd + C + N), P_w1 = the actuated columns of P_w, tau_a = the minimal-norm
// solution of P_w1 tau_a = tau~ (minimalNormSolve, itself checked against the
// pseudo-inverse above). The controller never forms P_w.
kin::ActuatorVector paperTorque(const model::Mechanism& m, const Case& c, double kp, double kd) {
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  const dyn::InertialModel model = dyn::InertialModel::fromMechanism(m);
  dyn::DynamicsState d;
  if (dyn::evaluate(model, c.s.q, c.s.qd, d) != kin::Status::kOk) std::abort();
  const Eigen::Vector2d a_cmd = c.ref.a + kp * (c.ref.p - c.s.X) + kd * (c.ref.v - c.s.X_dot);
  kin::VelocityMap J_dot;
  kin::velocityMapDot(g, c.s.q, c.s.qd, J_dot);
  const Eigen::VectorXd qdd_cmd = c.s.J * a_cmd + J_dot * c.s.X_dot;
  const Eigen::MatrixXd M = d.M;
  const dyn::JointVector tau_tilde = Eigen::VectorXd(
      Eigen::MatrixXd(d.P_w) * (M * qdd_cmd + Eigen::VectorXd(d.C) + Eigen::VectorXd(d.N)));
  PwColumns P_w1(g.numJoints(), g.num_actuated);
  for (int k = 0; k < g.num_actuated; ++k) {
    P_w1.col(k) = d.P_w.col(g.actuated[static_cast<std::size_t>(k)]);
  }
  kin::ActuatorVector tau_a;
  if (!minimalNormSolve(P_w1, tau_tilde, tau_a)) std::abort();
  return tau_a;
}

TEST(MinimalNormRank2, MatchesThePseudoInverseOfJaTranspose) {
  std::mt19937 rng(9);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int c = 0; c < 300; ++c) {
    const int nu = 2 + c % 7;
    Eigen::MatrixXd Ja(nu, 2);
    for (int i = 0; i < nu; ++i) Ja.row(i) << nd(rng), nd(rng);
    if (c % 3 == 0) Ja.col(0) *= 1e-3;  // badly scaled columns: the pivoting
    const Eigen::Vector2d F(nd(rng), nd(rng));
    kin::ActuatorVector x;
    ASSERT_TRUE(minimalNormRank2(kin::ActuationJacobianT(Ja), F, x));
    const Eigen::VectorXd expected =
        Ja.transpose().completeOrthogonalDecomposition().pseudoInverse() * F;
    EXPECT_LT((Eigen::VectorXd(x) - expected).norm(), 1e-9 * (1.0 + expected.norm())) << c;
  }
  Eigen::MatrixXd rank1(4, 2);
  rank1 << 1, 2, -1, -2, 0.5, 1, 3, 6;
  kin::ActuatorVector x;
  EXPECT_FALSE(minimalNormRank2(kin::ActuationJacobianT(rank1), Eigen::Vector2d(1, 0), x));
  EXPECT_FALSE(minimalNormRank2(kin::ActuationJacobianT(Eigen::MatrixXd::Zero(3, 2)),
                                Eigen::Vector2d(1, 0), x));
}

// The controller's O(N) tau_a = G~^T J^T (M Theta_dd_cmd + C + N) against the paper's P_w1
// form (paperTorque), on the rig with and without gravity, and on N = 2..8 chains (all
// actuated, d = N - 2), where P_w1 has more columns than its rank by d.
TEST(ComputedTorque, MinimalNormDistributionEqualsThePapersPw1Form) {
  std::vector<std::pair<std::string, model::Mechanism>> rigs = {
      {"rig", rigWithGravity(false)}, {"rig with gravity", rigWithGravity(true)}};
  for (int n = 2; n <= kin::kMaxChains; ++n) {
    model::Mechanism m = test::evenChains(n);
    m.gravity = {0.0, -9.81};
    rigs.emplace_back(std::to_string(n) + " chains", m);
  }
  for (const auto& [name, m] : rigs) {
    const kin::Geometry g = kin::Geometry::fromMechanism(m);
    ComputedTorqueController ct(m, {400.0, 40.0, false});
    test::WorkspaceSampler sampler(g, 31);
    int compared = 0;
    for (int k = 0; k < 100; ++k) {
      const Case c = randomCase(g, sampler);
      kin::ActuatorVector tau_a;
      const Status st = ct.compute(c.s, c.ref, tau_a);
      if (st == Status::kSingular) continue;  // a chain near its own singularity
      ASSERT_EQ(st, Status::kOk) << name << " case " << k;
      const kin::ActuatorVector expected = paperTorque(m, c, 400.0, 40.0);
      EXPECT_LT((Eigen::VectorXd(tau_a) - Eigen::VectorXd(expected)).norm(),
                1e-8 * (1.0 + expected.norm()))
          << name << " case " << k;
      ++compared;
    }
    EXPECT_GE(compared, 90) << name;
  }
}

TEST(ComputedTorque, ClosedLoopAccelerationIsTheCommandedOne) {
  // Error dynamics eq. (16): with tau_a applied, the constrained dynamics (eq. 10-12) give
  // X_dd = X_dd_d + K_p e + K_d e_dot, i.e. e_dd + K_d e_dot + K_p e = 0.
  for (bool gravity : {false, true}) {
    const model::Mechanism m = rigWithGravity(gravity);
    const kin::Geometry g = kin::Geometry::fromMechanism(m);
    const double kp = 900.0;
    const double kd = 60.0;
    ComputedTorqueController ct(m, {kp, kd, false});
    const dyn::InertialModel model = dyn::InertialModel::fromMechanism(m);
    test::WorkspaceSampler sampler(g, 77);
    for (int k = 0; k < 200; ++k) {
      const Case c = randomCase(g, sampler);
      kin::ActuatorVector tau_a;
      ASSERT_EQ(ct.compute(c.s, c.ref, tau_a), Status::kOk);
      dyn::DynamicsState d;
      ASSERT_EQ(dyn::evaluate(model, c.s.q, c.s.qd, d), kin::Status::kOk);
      kin::JointVector tau, qdd;
      kin::ConstraintVector lambda;
      dyn::ambientTorque(g, tau_a, tau);
      dyn::forwardDynamics(d, c.s.qd, tau, qdd, lambda);
      const Eigen::Vector2d commanded =
          c.ref.a + kp * (c.ref.p - c.s.X) + kd * (c.ref.v - c.s.X_dot);
      for (int chain = 0; chain < g.num_chains; ++chain) {
        const Eigen::Vector2d X_dd = tipAcceleration(g, chain, c.s.q, c.s.qd, qdd);
        EXPECT_LT((X_dd - commanded).norm(), 1e-9 * (1.0 + commanded.norm()))
            << "case " << k << " chain " << chain + 1 << (gravity ? " (gravity)" : "");
      }
    }
  }
}

TEST(ComputedTorque, ReportsRankLossAtTheUmbrellaPoint) {
  // Paper Example 3: with theta1..3 actuated on branch (-1,-1,-1), G^T (and so P_w1) has
  // rank 1 where the three distal links are parallel: phi2 = phi3 = phi1 - pi. Exactly:
  // elbows E2 = E3 on the bisector y = 0 of A2 A3 (|E - A2| = l2), E1 = E2 - 2 l1 e(phi1) with
  // |E1| = l2, and X = E2 - l1 e(phi1).
  model::Mechanism m = test::rig();
  m.chains[0].branch = m.chains[1].branch = m.chains[2].branch = -1;
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  const double l1 = 0.175, l2 = 0.3;
  const Eigen::Vector2d E2(0.46 - std::sqrt(l2 * l2 - 0.155 * 0.155), 0.0);
  const double c = (E2.squaredNorm() + 4 * l1 * l1 - l2 * l2) / (2.0 * E2.x() * 2.0 * l1);
  const double phi1 = -std::acos(c);
  const Eigen::Vector2d u(std::cos(phi1), std::sin(phi1));
  const Eigen::Vector2d X = E2 - l1 * u;
  EXPECT_LT((X - Eigen::Vector2d(0.11236, 0.14961)).norm(), 1e-4);  // the paper's point
  EndEffectorState s;
  exactState(g, X, Eigen::Vector2d::Zero(), s);  // G~ is singular here: status kSingular
  ComputedTorqueController ct(m, {});
  TrajectorySample ref;
  ref.p = X;
  ref.a = {1.0, 0.0};
  kin::ActuatorVector tau_a;
  EXPECT_EQ(ct.compute(s, ref, tau_a), Status::kSingular);
  EXPECT_EQ(tau_a.norm(), 0.0);
}

TEST(Preload, ChangesNoAcceleration) {
  const model::Mechanism m = rigWithGravity(true);
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ComputedTorqueController ct(m, {400.0, 40.0, false});
  const dyn::InertialModel model = dyn::InertialModel::fromMechanism(m);
  PreloadConfig p;
  p.v.resize(3);
  p.v << 0.7, -0.4, 1.1;
  p.min_torque = 0.5;
  TorqueDistributor with(kin::ActuatorVector::Constant(3, 1e3), p);
  test::WorkspaceSampler sampler(g, 5);
  for (int k = 0; k < 100; ++k) {
    const Case c = randomCase(g, sampler);
    kin::ActuatorVector tau_m, tau_p;
    ASSERT_EQ(ct.compute(c.s, c.ref, tau_m), Status::kOk);
    // (kRedistributed where a drive with a tiny null-space component caps the preload.)
    ASSERT_NE(with.distribute(c.s.GT, c.s.G_tilde, tau_m, tau_p).status, Status::kSaturated);
    ASSERT_GT((tau_p - tau_m).norm(), 0.1);  // a real preload
    dyn::DynamicsState d;
    ASSERT_EQ(dyn::evaluate(model, c.s.q, c.s.qd, d), kin::Status::kOk);
    kin::JointVector tau, qdd_m, qdd_p;
    kin::ConstraintVector lambda_m, lambda_p;
    dyn::ambientTorque(g, tau_m, tau);
    dyn::forwardDynamics(d, c.s.qd, tau, qdd_m, lambda_m);
    dyn::ambientTorque(g, tau_p, tau);
    dyn::forwardDynamics(d, c.s.qd, tau, qdd_p, lambda_p);
    EXPECT_LT((qdd_p - qdd_m).norm(), 1e-9 * (1.0 + qdd_m.norm())) << "case " << k;
    // It is all internal force: the multipliers (constraint forces, eq. 10) change.
    EXPECT_GT((lambda_p - lambda_m).norm(), 1e-3);
  }
}

TEST(Preload, KeepsEveryDriveAwayFromZeroAlongTheDemoCircle) {
  // On the demo circle n = g_1 x g_2 has all three components positive (min ~0.066): the
  // preload along +n drives every motor positive. At 0.5 Hz and 1 Hz the computed-torque
  // motion torque (peak ~1.2 N m at 1 Hz) plus a 0.1 N m minimum stays within the 5 N m
  // limits, so no drive's torque crosses zero.
  const model::Mechanism m = test::rig();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ComputedTorqueController ct(m, {});
  const double tau_min = 0.1;
  PreloadConfig p;
  p.min_torque = tau_min;
  p.sign = +1;
  TorqueDistributor none(TorqueDistributor::driveLimits(m), PreloadConfig{});
  TorqueDistributor with(TorqueDistributor::driveLimits(m), p);
  for (double f : {0.5, 1.0}) {
    CircleTrajectory::Params cp;
    cp.centre = {0.30, 0.0};
    cp.radius = 0.08;
    cp.frequency = f;
    cp.duration = 3.0;
    const Trajectory tr = CircleTrajectory(cp);
    double min_without = 1e9;
    double min_with = 1e9;
    double max_with = 0.0;
    int sign_changes = 0;
    kin::ActuatorVector previous;
    for (double t = 0.0; t <= 3.0; t += 1e-3) {
      const TrajectorySample ref = tr.sample(t);
      EndEffectorState s;
      ASSERT_EQ(exactState(g, ref.p, ref.v, s), Status::kOk);
      kin::ActuatorVector tau_m, tau0, tau1;
      ASSERT_EQ(ct.compute(s, ref, tau_m), Status::kOk);
      ASSERT_EQ(none.distribute(s.GT, s.G_tilde, tau_m, tau0).status, Status::kOk);
      ASSERT_EQ(with.distribute(s.GT, s.G_tilde, tau_m, tau1).status, Status::kOk) << t;
      if (t > 0.5) min_without = std::min(min_without, tau0.cwiseAbs().minCoeff());
      min_with = std::min(min_with, tau1.cwiseAbs().minCoeff());
      max_with = std::max(max_with, tau1.cwiseAbs().maxCoeff());
      if (previous.size() == 3) {
        for (int i = 0; i < 3; ++i) sign_changes += (previous(i) > 0) != (tau1(i) > 0);
      }
      previous = tau1;
      // Motion unchanged: the same generalized force G tau (eq. 2).
      EXPECT_LT((s.GT.transpose() * (tau1 - tau0)).norm(), 1e-9);
    }
    EXPECT_LT(min_without, 0.01) << "f = " << f << ": the motion torque alone crosses zero";
    EXPECT_GE(min_with, tau_min - 1e-9) << "f = " << f;
    EXPECT_EQ(sign_changes, 0) << "f = " << f;
    EXPECT_LE(max_with, 5.0) << "f = " << f;
  }
}

TEST(Saturation, RedistributesTheFastDemoCircleWithinTheLimits) {
  // At 2 Hz the motion torque alone peaks near 4.9 N m: a 0.1 N m preload does not fit
  // everywhere. Where it does not, the null-space coefficient is pulled back into the
  // limits (kRedistributed), the motion torque is kept, and no limit is exceeded.
  const model::Mechanism m = test::rig();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  ComputedTorqueController ct(m, {});
  PreloadConfig p;
  p.min_torque = 0.1;
  TorqueDistributor with(TorqueDistributor::driveLimits(m), p);
  CircleTrajectory::Params cp;
  cp.centre = {0.30, 0.0};
  cp.radius = 0.08;
  cp.frequency = 2.0;
  cp.duration = 3.0;
  const Trajectory tr = CircleTrajectory(cp);
  int redistributed = 0;
  for (double t = 0.0; t <= 3.0; t += 1e-3) {
    const TrajectorySample ref = tr.sample(t);
    EndEffectorState s;
    ASSERT_EQ(exactState(g, ref.p, ref.v, s), Status::kOk);
    kin::ActuatorVector tau_m, tau;
    ASSERT_EQ(ct.compute(s, ref, tau_m), Status::kOk);
    const DistributionResult r = with.distribute(s.GT, s.G_tilde, tau_m, tau);
    ASSERT_NE(r.status, Status::kSaturated) << t;
    redistributed += r.status == Status::kRedistributed;
    EXPECT_LE(tau.cwiseAbs().maxCoeff(), 5.0);
    EXPECT_LT((s.GT.transpose() * (tau - tau_m)).norm(), 1e-9);
  }
  EXPECT_GT(redistributed, 100);
}

}  // namespace
}  // namespace pkm::ctl
