#pragma once
// The modified computed-torque controller of paper §4.2b, eq. (15)-(16), with the
// minimal-norm distribution of the reduced generalized force over the actuators.
//
//   a_cmd = phi_dd_d + K_p e + K_d e_dot,  e = phi_d - phi     (phi = X, the independent coords)
//   tau~  = M~ J a_cmd + C~ + N~ + M~ J_dot phi_dot             (eq. 15 with the C~ correction
//                                                                C~ <- C~ + M~ J_dot phi_dot)
//         = P_w (M Theta_dd_cmd + C + N),  Theta_dd_cmd = J a_cmd + J_dot phi_dot
//           (M~ = P_w M by Lemma 1, C~ = P_w C, N~ = P_w N, eq. 11)
//   P_w1 tau_a = tau~   (P_w1 = the actuated columns of P_w: P_w tau = P_w1 tau_a, tau_p = 0)
// P_w1 has rank n - m = 2 < nu: tau_a is its minimal-norm solution (the paper: "minimal norm
// solution by SVD method or other methods"). The same solution in O(N) (compute(): P_w is
// never formed): P_w1 tau_a = tau~ holds exactly when G tau_a = F = J^T (M Theta_dd_cmd + C
// + N), the reduced force of Lemma 1, so tau_a = G~^T F (minimalNormRank2 below).
// minimalNormSolve keeps the paper's form over P_w1, the reference the tests check against.
// Then the closed loop obeys M~ J (e_dd + K_d e_dot + K_p e) = 0 (eq. 16).
//
// Beyond the paper (off by default): a friction feedforward b theta_a_dot + c sat(theta_a_dot)
// from the drives' configured friction, at the reference joint rates G^T X_d_dot.

#include <Eigen/Core>

#include "pkm/control/state_estimator.hpp"
#include "pkm/control/status.hpp"
#include "pkm/control/trajectory.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::ctl {

struct ComputedTorqueGains {
  double kp = 1600.0;  ///< K_p = kp I, 1/s^2 (omega^2)
  double kd = 80.0;    ///< K_d = kd I, 1/s (2 zeta omega)
  bool friction_feedforward = false;
};

using PwColumns = kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>;

/// The minimal-norm solution x of P x = b for a consistent system of rank 2 (P n x nu):
/// an orthonormal basis U of P's row space by Gram-Schmidt with pivoting over P's rows, then
/// x = U z with (P U) z = b solved by a QR of the n x 2 matrix P U. x lies in the row space
/// (orthogonal to null(P)), hence has the least norm among all solutions. Returns false when
/// the rank is below 2 (second pivot below rank_tol times the first). Real-time safe.
bool minimalNormSolve(const PwColumns& P, const dyn::JointVector& b, kin::ActuatorVector& x,
                      double rank_tol = 1e-9) noexcept;

/// The minimal-norm solution x of Ja^T x = F for Ja (nu x 2) of rank 2: x = Ja (Ja^T Ja)^-1 F
/// (= G~^T F for Ja = G^T), by a Gram-Schmidt QR of Ja's two columns with pivoting. False
/// when the second pivot is below rank_tol times the first (an actuation singularity). O(nu),
/// real-time safe.
bool minimalNormRank2(const kin::ActuationJacobianT& Ja, const Eigen::Vector2d& F,
                      kin::ActuatorVector& x, double rank_tol = 1e-9) noexcept;

class ComputedTorqueController {
 public:
  /// Configure-time. Friction values are read from the mechanism's drives.
  ComputedTorqueController(const model::Mechanism& m, const ComputedTorqueGains& gains);
  ComputedTorqueController(const dyn::InertialModel& model, const ComputedTorqueGains& gains);

  /// tau_a at the estimate s for the reference ref. Real-time safe.
  Status compute(const EndEffectorState& s, const TrajectorySample& ref,
                 kin::ActuatorVector& tau_a) noexcept;

  const ComputedTorqueGains& gains() const { return gains_; }
  const dyn::InertialModel& model() const { return model_; }
  /// Introspection of the last compute().
  const Eigen::Vector2d& commandedAcceleration() const { return a_cmd_; }
  const dyn::JointVector& commandedJointAcceleration() const { return qdd_cmd_; }
  /// M Theta_dd_cmd + C + N of the last compute (eq. 7 with lambda = 0).
  const dyn::JointVector& openChainForce() const { return w_; }
  /// The reduced force F = J^T (M Theta_dd_cmd + C + N) of the last compute (Lemma 1).
  const Eigen::Vector2d& reducedForce() const { return F_; }

 private:
  void configure();

  dyn::InertialModel model_;
  ComputedTorqueGains gains_;
  std::array<double, kin::kMaxJoints> viscous_{};  ///< per actuator, N m s/rad
  std::array<double, kin::kMaxJoints> coulomb_{};  ///< per actuator, N m
  kin::VelocityMap J_dot_;
  Eigen::Vector2d a_cmd_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d F_ = Eigen::Vector2d::Zero();
  dyn::JointVector qdd_cmd_, w_;
  kin::ActuationJacobianT J_a_;
};

}  // namespace pkm::ctl
