// The extended Lagrangian model of the cut-open chains (paper §4.2a, eq. 7-13).

#include "pkm/dynamics/dynamics.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "pkm/kinematics/closure.hpp"

namespace pkm::dyn {

namespace {

/// A M^-1 A^T below this (smallest Cholesky pivot^2 relative to the largest diagonal entry)
/// is treated as singular: the constraints are (nearly) dependent.
constexpr double kRankTol = 1e-12;

using ConstraintJacobianT = BoundedMatrix<kMaxJoints, kMaxConstraints>;  ///< n x m

/// Inertial constants of chain i's 2x2 block in (theta_i, phi_i):
///   T_i = 1/2 a th_d^2 + 1/2 b ph_d^2 + h cos(ph - th) th_d ph_d,
///   V_i = -g . (w_th e(th) + w_ph e(ph)) (+ const).
struct ChainConstants {
  double a, b, h, w_th, w_ph;
};

ChainConstants chainConstants(const InertialModel& model, int i) {
  const auto k = static_cast<std::size_t>(i);
  const kin::Geometry& g = model.geometry;
  const InertialModel::Chain& c = model.chains[k];
  const double l2 = g.l2[k];
  const double l1 = g.l1[k];
  ChainConstants cc{};
  // Proximal link about A_i (parallel axis), distal COM mass and tip mass at radius l2.
  cc.a = c.I2 + c.m2 * c.c2 * c.c2 + (c.m1 + c.tip_mass) * l2 * l2 +
         model.rotor_inertia[static_cast<std::size_t>(g.theta(i))];
  // Distal link about its COM plus the COM's and the tip mass' motion relative to the elbow.
  cc.b = c.I1 + c.m1 * c.c1 * c.c1 + c.tip_mass * l1 * l1 +
         model.rotor_inertia[static_cast<std::size_t>(g.phi(i))];
  cc.h = (c.m1 * c.c1 + c.tip_mass * l1) * l2;
  cc.w_th = c.m2 * c.c2 + (c.m1 + c.tip_mass) * l2;
  cc.w_ph = c.m1 * c.c1 + c.tip_mass * l1;
  return cc;
}

/// Chain i's 2x2 block of M, and its entries of C and N, at (q, qd) (eq. 7).
struct ChainTerms {
  double M_tt, M_pp, M_tp;  ///< M(theta, theta), M(phi, phi), M(theta, phi)
  double C_t, C_p, N_t, N_p;
};

ChainTerms chainTerms(const InertialModel& model, int i, const JointVector& q,
                      const JointVector& qd) {
  const kin::Geometry& g = model.geometry;
  const double th = q(g.theta(i));
  const double ph = q(g.phi(i));
  const double thd = qd(g.theta(i));
  const double phd = qd(g.phi(i));
  const double cd = std::cos(ph - th);
  const double sd = std::sin(ph - th);
  const ChainConstants k = chainConstants(model, i);
  const Eigen::Vector2d& grav = model.gravity;
  ChainTerms t{};
  // M: block diagonal per chain (eq. 7), symmetric positive definite (checked at configure).
  t.M_tt = k.a;
  t.M_pp = k.b;
  t.M_tp = k.h * cd;
  // C = d/dt(dT/dq_d) - dT/dq - M q_dd: the centrifugal terms of the two-link chain.
  t.C_t = -k.h * sd * phd * phd;
  t.C_p = k.h * sd * thd * thd;
  // N = dV/dq with V = -g . sum(m p): d e(a)/da = e_perp(a) = (-sin a, cos a).
  t.N_t = -k.w_th * (-grav.x() * std::sin(th) + grav.y() * std::cos(th));
  t.N_p = -k.w_ph * (-grav.x() * std::sin(ph) + grav.y() * std::cos(ph));
  return t;
}

}  // namespace

kin::Status evaluate(const InertialModel& model, const JointVector& q, const JointVector& qd,
                     DynamicsState& s) {
  const kin::Geometry& g = model.geometry;
  const int n = g.numJoints();
  const int m = g.numConstraints();
  if (q.size() != n || qd.size() != n || !q.allFinite() || !qd.allFinite()) {
    return kin::Status::kInvalidInput;
  }
  s.M.setZero(n, n);
  s.M_inv.setZero(n, n);
  s.C.resize(n);
  s.N.resize(n);
  for (int i = 0; i < g.num_chains; ++i) {
    const int ti = g.theta(i);
    const int pi = g.phi(i);
    const ChainTerms t = chainTerms(model, i, q, qd);
    s.M(ti, ti) = t.M_tt;
    s.M(pi, pi) = t.M_pp;
    s.M(ti, pi) = s.M(pi, ti) = t.M_tp;
    const double det = t.M_tt * t.M_pp - t.M_tp * t.M_tp;
    s.M_inv(ti, ti) = t.M_pp / det;
    s.M_inv(pi, pi) = t.M_tt / det;
    s.M_inv(ti, pi) = s.M_inv(pi, ti) = -t.M_tp / det;
    s.C(ti) = t.C_t;
    s.C(pi) = t.C_p;
    s.N(ti) = t.N_t;
    s.N(pi) = t.N_p;
  }
  kin::constraintJacobian(g, q, s.A);             // eq. (9)
  kin::constraintJacobianDot(g, q, qd, s.A_dot);  // d/dt of eq. (9)

  // (A M^-1 A^T)^-1, as in eq. (10)-(13).
  ConstraintJacobianT Minv_At;
  Minv_At.noalias() = s.M_inv * s.A.transpose();
  ConstraintMatrix AMAt;
  AMAt.noalias() = s.A * Minv_At;
  Eigen::LLT<ConstraintMatrix> llt(AMAt);
  const auto n_m = static_cast<Eigen::Index>(m);
  if (llt.info() != Eigen::Success) {
    s.AMAt_inv.setZero(n_m, n_m);
    s.P_w.setIdentity(n, n);
    s.P_T.setIdentity(n, n);
    return kin::Status::kSingular;
  }
  const double max_diag = AMAt.diagonal().maxCoeff();
  double min_pivot2 = max_diag;
  for (Eigen::Index r = 0; r < n_m; ++r) {
    const double p = llt.matrixLLT()(r, r);
    min_pivot2 = std::min(min_pivot2, p * p);
  }
  s.AMAt_inv.setIdentity(n_m, n_m);
  llt.solveInPlace(s.AMAt_inv);
  // K = (A M^-1 A^T)^-1 A  (m x n)
  kin::ConstraintJacobian K;
  K.noalias() = s.AMAt_inv * s.A;
  // P_T = I - M^-1 A^T (A M^-1 A^T)^-1 A                                  (eq. 13)
  s.P_T.setIdentity(n, n);
  s.P_T.noalias() -= Minv_At * K;
  // P_w = I - A^T (A M^-1 A^T)^-1 A M^-1                                  (eq. 11)
  kin::ConstraintJacobian K_Minv;
  K_Minv.noalias() = K * s.M_inv;
  s.P_w.setIdentity(n, n);
  s.P_w.noalias() -= s.A.transpose() * K_Minv;
  if (!(min_pivot2 > kRankTol * max_diag)) return kin::Status::kSingular;
  return kin::Status::kOk;
}

bool openChainForce(const InertialModel& model, const JointVector& q, const JointVector& qd,
                    const JointVector& qdd, JointVector& w) {
  const kin::Geometry& g = model.geometry;
  const int n = g.numJoints();
  if (q.size() != n || qd.size() != n || qdd.size() != n || !q.allFinite() || !qd.allFinite() ||
      !qdd.allFinite()) {
    return false;
  }
  w.resize(n);
  for (int i = 0; i < g.num_chains; ++i) {
    const int ti = g.theta(i);
    const int pi = g.phi(i);
    const ChainTerms t = chainTerms(model, i, q, qd);
    w(ti) = t.M_tt * qdd(ti) + t.M_tp * qdd(pi) + t.C_t + t.N_t;
    w(pi) = t.M_tp * qdd(ti) + t.M_pp * qdd(pi) + t.C_p + t.N_p;
  }
  return true;
}

void multiplier(const DynamicsState& s, const JointVector& qd, const JointVector& tau,
                ConstraintVector& lambda) {
  // lambda = (A M^-1 A^T)^-1 [-A_dot Theta_d + A M^-1 (C + N - tau)]       (eq. 10)
  JointVector w = s.C + s.N - tau;
  JointVector Minv_w;
  Minv_w.noalias() = s.M_inv * w;
  ConstraintVector rhs;
  rhs.noalias() = s.A * Minv_w;
  rhs.noalias() -= s.A_dot * qd;
  lambda.noalias() = s.AMAt_inv * rhs;
}

void forwardDynamics(const DynamicsState& s, const JointVector& qd, const JointVector& tau,
                     JointVector& qdd, ConstraintVector& lambda) {
  multiplier(s, qd, tau, lambda);
  // M Theta_dd = tau + A^T lambda - C - N                                  (eq. 7, 11-12)
  JointVector w = tau - s.C - s.N;
  w.noalias() += s.A.transpose() * lambda;
  qdd.noalias() = s.M_inv * w;
}

double kineticEnergy(const DynamicsState& s, const JointVector& qd) {
  return 0.5 * qd.dot(s.M * qd);
}

double potentialEnergy(const InertialModel& model, const JointVector& q) {
  const kin::Geometry& g = model.geometry;
  double v = 0.0;
  for (int i = 0; i < g.num_chains; ++i) {
    const ChainConstants k = chainConstants(model, i);
    const double th = q(g.theta(i));
    const double ph = q(g.phi(i));
    // V = -g . sum_bodies m p, measured from the base pivot A_i.
    v -= model.gravity.dot(k.w_th * Eigen::Vector2d(std::cos(th), std::sin(th)) +
                           k.w_ph * Eigen::Vector2d(std::cos(ph), std::sin(ph)));
  }
  return v;
}

void ambientTorque(const kin::Geometry& g, const kin::ActuatorVector& tau_a, JointVector& tau) {
  // tau = (tau_a, 0) up to the ordering of the actuated joints (paper §4.2a).
  tau.setZero(g.numJoints());
  for (int k = 0; k < g.num_actuated; ++k) tau(g.actuated[static_cast<std::size_t>(k)]) = tau_a(k);
}

}  // namespace pkm::dyn
