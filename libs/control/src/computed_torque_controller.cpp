#include "pkm/control/computed_torque_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pkm/kinematics/inverse_kinematics.hpp"

namespace pkm::ctl {

namespace {
constexpr double kFrictionSmoothing = 1e-2;  // rad/s: sign(v) ~ tanh(v / this)
}  // namespace

bool minimalNormSolve(const PwColumns& P, const dyn::JointVector& b, kin::ActuatorVector& x,
                      double rank_tol) noexcept {
  const Eigen::Index n = P.rows();
  const Eigen::Index nu = P.cols();
  x.setZero(nu);
  // Row space basis u1, u2 (in R^nu): pivoted Gram-Schmidt over the rows of P.
  Eigen::Index best = 0;
  double best_norm = -1.0;
  for (Eigen::Index r = 0; r < n; ++r) {
    const double norm = P.row(r).norm();
    if (norm > best_norm) {
      best_norm = norm;
      best = r;
    }
  }
  if (!(best_norm > 0.0) || !std::isfinite(best_norm)) return false;
  kin::ActuatorVector u1 = P.row(best).transpose() / best_norm;
  kin::ActuatorVector u2;
  double second = -1.0;
  for (Eigen::Index r = 0; r < n; ++r) {
    kin::ActuatorVector v = P.row(r).transpose();
    v -= u1.dot(v) * u1;
    const double norm = v.norm();
    if (norm > second) {
      second = norm;
      u2 = v;
    }
  }
  if (!(second > rank_tol * best_norm)) return false;
  u2 /= second;
  // (P U) z = b by modified Gram-Schmidt QR of the two columns of B = P U.
  dyn::JointVector q1 = P * u1;
  dyn::JointVector q2 = P * u2;
  const double r11 = q1.norm();
  q1 /= r11;
  const double r12 = q1.dot(q2);
  q2 -= r12 * q1;
  const double r22 = q2.norm();
  if (!(r22 > rank_tol * r11)) return false;
  q2 /= r22;
  const double z2 = q2.dot(b) / r22;
  const double z1 = (q1.dot(b) - r12 * z2) / r11;
  x = z1 * u1 + z2 * u2;
  return true;
}

bool minimalNormRank2(const kin::ActuationJacobianT& Ja, const Eigen::Vector2d& F,
                      kin::ActuatorVector& x, double rank_tol) noexcept {
  const Eigen::Index nu = Ja.rows();
  x.setZero(nu);
  // Ja P = Q R by Gram-Schmidt with column pivoting (Q nu x 2 orthonormal, R upper 2 x 2).
  // Ja^T Ja = P R^T R P^T, so x = Ja (Ja^T Ja)^-1 F = Q R^-T P^T F.
  const double n0 = Ja.col(0).norm();
  const double n1 = Ja.col(1).norm();
  const int first = n1 > n0 ? 1 : 0;
  const int second = 1 - first;
  const double r11 = std::max(n0, n1);
  if (!(r11 > 0.0) || !std::isfinite(r11)) return false;
  kin::ActuatorVector q1 = Ja.col(first) / r11;
  const double r12 = q1.dot(Ja.col(second));
  kin::ActuatorVector q2 = Ja.col(second) - r12 * q1;
  const double r22 = q2.norm();
  if (!(r22 > rank_tol * r11)) return false;
  q2 /= r22;
  // R^T y = P^T F by forward substitution.
  const double y1 = F(first) / r11;
  const double y2 = (F(second) - r12 * y1) / r22;
  x = y1 * q1 + y2 * q2;
  return true;
}

ComputedTorqueController::ComputedTorqueController(const model::Mechanism& m,
                                                   const ComputedTorqueGains& gains)
    : model_(dyn::InertialModel::fromMechanism(m)), gains_(gains) {
  const kin::Geometry& g = model_.geometry;
  for (int k = 0; k < g.num_actuated; ++k) {
    if (const model::Drive* d = m.driveFor(g.actuated[static_cast<std::size_t>(k)])) {
      viscous_[static_cast<std::size_t>(k)] = d->viscous_friction;
      coulomb_[static_cast<std::size_t>(k)] = d->coulomb_friction;
    }
  }
  configure();
}

ComputedTorqueController::ComputedTorqueController(const dyn::InertialModel& model,
                                                   const ComputedTorqueGains& gains)
    : model_(model), gains_(gains) {
  configure();
}

void ComputedTorqueController::configure() {
  if (!(gains_.kp > 0.0) || !(gains_.kd > 0.0) || !std::isfinite(gains_.kp) ||
      !std::isfinite(gains_.kd)) {
    throw std::invalid_argument("computed-torque gains must be positive and finite");
  }
  const kin::Geometry& g = model_.geometry;
  const int n = g.numJoints();
  qdd_cmd_.setZero(n);
  w_.setZero(n);
  J_a_.setZero(g.num_actuated, 2);
  J_dot_.setZero(n, 2);
}

Status ComputedTorqueController::compute(const EndEffectorState& s, const TrajectorySample& ref,
                                         kin::ActuatorVector& tau_a) noexcept {
  const kin::Geometry& g = model_.geometry;
  const int nu = g.num_actuated;
  tau_a.setZero(nu);
  if (!ref.p.allFinite() || !ref.v.allFinite() || !ref.a.allFinite()) {
    return Status::kInvalidInput;
  }
  // Commanded acceleration of the independent coordinates (eq. 15-16).
  a_cmd_ = ref.a + gains_.kp * (ref.p - s.X) + gains_.kd * (ref.v - s.X_dot);
  // Theta_dd_cmd = J a_cmd + J_dot phi_dot: the J_dot term is the paper's C~ correction.
  if (kin::velocityMapDot(g, s.q, s.qd, J_dot_) != kin::Status::kOk) return Status::kSingular;
  qdd_cmd_.noalias() = s.J * a_cmd_;
  qdd_cmd_.noalias() += J_dot_ * s.X_dot;
  // w = M Theta_dd_cmd + C + N at the estimate (eq. 7, the cut-open chains), O(N).
  if (!dyn::openChainForce(model_, s.q, s.qd, qdd_cmd_, w_)) return Status::kInvalidInput;
  // The paper's P_w1 tau_a = tau~ = P_w w (eq. 15) holds exactly when J^T tau = J^T w with
  // tau = (tau_a, 0): null(P_w) = range(A^T) = null(J^T) (P_w A^T = 0, A J = 0, both of
  // rank m). J^T tau = J_a^T tau_a, J_a = the actuated rows of J = G^T (eq. 1), so the
  // solution sets agree and so do their minimal-norm elements:
  //   tau_a = G^T (G G^T)^-1 J^T w = G~^T F,   F = J^T w  (the reduced force, Lemma 1).
  // O(N), where forming P_w is O(N^3); checked against the P_w1 form in the tests.
  F_ = s.J.transpose() * w_;
  for (int k = 0; k < nu; ++k) J_a_.row(k) = s.J.row(g.actuated[static_cast<std::size_t>(k)]);
  if (!minimalNormRank2(J_a_, F_, tau_a)) {
    tau_a.setZero(nu);
    return Status::kSingular;
  }
  if (gains_.friction_feedforward) {
    for (int k = 0; k < nu; ++k) {
      const int j = g.actuated[static_cast<std::size_t>(k)];
      const double rate = s.J.row(j).dot(ref.v);  // theta_a_dot(X_d) ~ G^T X_d_dot
      const auto kk = static_cast<std::size_t>(k);
      tau_a(k) += viscous_[kk] * rate + coulomb_[kk] * std::tanh(rate / kFrictionSmoothing);
    }
  }
  if (!tau_a.allFinite()) {
    tau_a.setZero(nu);
    return Status::kSingular;
  }
  return Status::kOk;
}

}  // namespace pkm::ctl
