#pragma once
// What happens to a motion torque before it reaches the drives: the internal-force
// (antagonistic preload) part in the null space of G, and the drive limits.
//
// The actuator torques that realise one generalized force differ by null(G) (paper eq. 2-4):
// tau = tau_m + tau_n with G tau_n = 0. tau_n moves nothing; it only sets the internal force
// (the constraint-force dynamics of eq. 14 receives (I - P_w) tau). Two uses:
//  - Preload (eq. 4): tau_pre = (I - G^T (G G^T)^-1 G) v for a configured v, plus, when a
//    minimum drive torque tau_min > 0 is configured, the smallest multiple alpha >= 0 of the
//    unit null vector n such that every drive's torque keeps the sign of n_i with
//    |tau_i| >= tau_min (no zero crossings: against backlash). Drives with |n_i| < 1e-3 cannot
//    be preloaded and are skipped.
//  - Saturation (beyond the paper): when a drive would exceed its limit, tau = tau_0 + N beta
//    (N an orthonormal basis of null(G), beta in R^d, d = nu - 2) with the least ||beta||
//    such that |tau_i| <= L_i for every drive: the motion torque is kept exactly and the
//    requested preload as nearly as the limits allow (status kRedistributed). For d = 1 the
//    feasible set is the intersection of per-drive intervals of alpha = beta (closed form,
//    alpha closest to 0); for d > 1 it is a polytope and the problem a strictly convex QP,
//    solved exactly by a bounded dual active-set method (null_space_qp.hpp, with its proof of
//    termination). When no such beta exists the motion torque is scaled to the largest
//    feasible fraction s* (an LP in (s, beta); closed form below for d = 1, by LP duality in
//    null_space_qp.hpp for any d) and the null component chosen inside the limits nearest the
//    requested preload, by the same problem at s* tau_m; this keeps the direction of the
//    generalized force G tau (status kSaturated). The preload is not scaled: it lives in
//    null(G) and is re-chosen within the limits. With nu = 2 (no redundancy) only the
//    scaling applies.
// The null vector of nu = 3 is n = normalise(g_1 x g_2) for the columns g_1, g_2 of G^T
// (continuous in the configuration); for nu > 3 an orthonormal basis by Gram-Schmidt on
// I - G^T G~, oriented for continuity with the previous cycle's first vector. The adaptive
// preload (tau_min) acts along that first vector n.

#include <Eigen/Core>

#include "pkm/control/null_space_qp.hpp"
#include "pkm/control/status.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::ctl {

struct PreloadConfig {
  kin::ActuatorVector v;    ///< N m, projected on null(G) each cycle (eq. 4); empty = none
  double min_torque = 0.0;  ///< N m, minimum |tau_i| kept by the adaptive preload; 0 = off
  int sign = +1;            ///< +1: preload along n, -1: along -n (the antagonism pattern)
};

struct DistributionResult {
  Status status = Status::kOk;  ///< kOk, kRedistributed or kSaturated
  double scale = 1.0;           ///< fraction of the motion torque applied (1 unless saturated)
  double preload = 0.0;         ///< coefficient of the (adaptive + projected) preload along n
  double alpha = 0.0;           ///< extra null-space coefficient along n chosen for the limits
  double correction = 0.0;      ///< ||N beta||: the whole extra null component (|alpha| if d = 1)
  int iterations = 0;           ///< active-set steps of the null-space QP (d > 1; 0 for d = 1)
  QpStatus qp = QpStatus::kOptimal;  ///< status of the last null-space QP solved (d > 1)
};

/// Closed interval [lo, hi] (empty when lo > hi).
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool empty() const { return lo > hi; }
};

/// {alpha : |tau0_i + alpha n_i| <= L_i for every i}. Real-time safe.
Interval feasibleInterval(const kin::ActuatorVector& tau0, const kin::ActuatorVector& n,
                          const kin::ActuatorVector& limits) noexcept;

/// The largest s in [0, 1] for which some beta gives |s tau_m,i + beta n_i| <= L_i for all i
/// (n may be empty: no redundancy). Closed form: the intervals of beta intersect iff every
/// pair does, so s* = min(1, min_{i<j} (w_i + w_j) / |r_i - r_j|, min_{n_i = 0} L_i/|tau_i|)
/// with r_i = tau_m,i / n_i and w_i = L_i / |n_i|. Real-time safe.
double feasibleScale(const kin::ActuatorVector& tau_m, const kin::ActuatorVector& n,
                     const kin::ActuatorVector& limits) noexcept;

/// The limit handling of the class below on given data: tau_m (motion), preload coefficient
/// along n (tau_0 = tau_m + preload n), n (unit, or empty), limits L > 0. Real-time safe.
DistributionResult fitLimits(const kin::ActuatorVector& tau_m, double preload,
                             const kin::ActuatorVector& n, const kin::ActuatorVector& limits,
                             kin::ActuatorVector& tau) noexcept;

/// Any degree of redundancy d = N.cols() >= 1: tau_m (motion), p (preload, in null(G):
/// tau_0 = tau_m + p), N (orthonormal basis of null(G), nu x d), G^T, limits L > 0. The
/// least ||beta|| with |tau_0 + N beta| <= L (kRedistributed), or, when there is none, the
/// largest s with s tau_m + p + N beta within the limits and beta the least there
/// (kSaturated); alpha is beta along the first column of N. Real-time safe.
DistributionResult fitLimits(const kin::ActuatorVector& tau_m, const kin::ActuatorVector& p,
                             const NullBasis& N, const kin::ActuationJacobianT& GT,
                             const kin::ActuatorVector& limits, kin::ActuatorVector& tau) noexcept;

/// Orthonormal basis of null(G) (nu - 2 columns) into basis; returns its dimension.
/// prev_first (may be empty) orients the first vector for continuity (nu > 3).
int nullSpaceBasis(const kin::ActuationJacobianT& GT, const kin::ForwardMap& G_tilde,
                   const kin::ActuatorVector& prev_first,
                   kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>& basis) noexcept;

class TorqueDistributor {
 public:
  /// limits: per actuator, N m, > 0 (infinity allowed). Throws std::invalid_argument.
  TorqueDistributor(const kin::ActuatorVector& limits, const PreloadConfig& preload);
  /// Limits from the mechanism's drives (an actuator without a drive is unlimited).
  static kin::ActuatorVector driveLimits(const model::Mechanism& m);

  /// tau_a from the motion torque at the configuration with G^T, G~. Real-time safe.
  DistributionResult distribute(const kin::ActuationJacobianT& GT, const kin::ForwardMap& G_tilde,
                                const kin::ActuatorVector& tau_motion,
                                kin::ActuatorVector& tau_a) noexcept;

  /// The unit null vector n of the last distribute() (empty for nu = 2).
  const kin::ActuatorVector& nullVector() const { return n_; }
  const kin::ActuatorVector& limits() const { return limits_; }
  const PreloadConfig& preload() const { return preload_; }

 private:
  kin::ActuatorVector limits_;
  PreloadConfig preload_;
  kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints> basis_;
  NullBasis N_;
  kin::ActuatorVector n_, v_range_, v_null_, tau0_, p_;
};

}  // namespace pkm::ctl
