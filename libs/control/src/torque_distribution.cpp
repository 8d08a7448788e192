#include "pkm/control/torque_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "pkm/kinematics/actuation.hpp"

namespace pkm::ctl {

namespace {
constexpr double kZeroComponent = 1e-12;    // |n_i| below this: drive i does not see n
constexpr double kPreloadComponent = 1e-3;  // |n_i| below this: drive i is not preloaded
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

Interval feasibleInterval(const kin::ActuatorVector& tau0, const kin::ActuatorVector& n,
                          const kin::ActuatorVector& limits) noexcept {
  Interval r{-kInf, kInf};
  for (Eigen::Index i = 0; i < tau0.size(); ++i) {
    if (std::fabs(n(i)) < kZeroComponent) {
      if (std::fabs(tau0(i)) > limits(i)) return {kInf, -kInf};
      continue;
    }
    const double a = (-limits(i) - tau0(i)) / n(i);
    const double b = (limits(i) - tau0(i)) / n(i);
    r.lo = std::max(r.lo, std::min(a, b));
    r.hi = std::min(r.hi, std::max(a, b));
  }
  return r;
}

double feasibleScale(const kin::ActuatorVector& tau_m, const kin::ActuatorVector& n,
                     const kin::ActuatorVector& limits) noexcept {
  double s = 1.0;
  const Eigen::Index nu = tau_m.size();
  const bool has_null = n.size() == nu;
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!has_null || std::fabs(n(i)) < kZeroComponent) {
      if (std::fabs(tau_m(i)) > 0.0) s = std::min(s, limits(i) / std::fabs(tau_m(i)));
      continue;
    }
    // beta in [-w_i - s r_i, w_i - s r_i]; pairs (i, j) intersect iff s |r_i - r_j| <= w_i + w_j.
    const double ri = tau_m(i) / n(i);
    const double wi = limits(i) / std::fabs(n(i));
    for (Eigen::Index j = i + 1; j < nu; ++j) {
      if (std::fabs(n(j)) < kZeroComponent) continue;
      const double rj = tau_m(j) / n(j);
      const double wj = limits(j) / std::fabs(n(j));
      const double d = std::fabs(ri - rj);
      if (d > 0.0) s = std::min(s, (wi + wj) / d);
    }
  }
  return std::max(0.0, s);
}

DistributionResult fitLimits(const kin::ActuatorVector& tau_m, double preload,
                             const kin::ActuatorVector& n, const kin::ActuatorVector& limits,
                             kin::ActuatorVector& tau) noexcept {
  DistributionResult r;
  const Eigen::Index nu = tau_m.size();
  const bool has_null = n.size() == nu;
  r.preload = has_null ? preload : 0.0;
  tau = tau_m;
  if (has_null) tau += r.preload * n;
  bool within = true;
  for (Eigen::Index i = 0; i < nu; ++i) within = within && std::fabs(tau(i)) <= limits(i);
  if (within) return r;
  if (has_null) {
    // Redistribute through null(G): the motion torque is kept exactly.
    const Interval iv = feasibleInterval(tau, n, limits);
    if (!iv.empty()) {
      r.alpha = std::clamp(0.0, iv.lo, iv.hi);
      r.correction = std::fabs(r.alpha);
      tau += r.alpha * n;
      r.status = Status::kRedistributed;
      return r;
    }
  }
  // No feasible distribution: the largest feasible fraction of the motion torque, with the
  // null component inside the limits, nearest the requested preload.
  r.status = Status::kSaturated;
  r.scale = feasibleScale(tau_m, n, limits);
  tau = r.scale * tau_m;
  if (has_null) {
    const Interval iv = feasibleInterval(tau, n, limits);
    const double beta = iv.empty() ? 0.5 * (iv.lo + iv.hi) : std::clamp(r.preload, iv.lo, iv.hi);
    tau += beta * n;
    r.alpha = beta - r.preload;
    r.correction = std::fabs(r.alpha);
  }
  // Rounding of the closed form: the result never exceeds a limit.
  for (Eigen::Index i = 0; i < nu; ++i) tau(i) = std::clamp(tau(i), -limits(i), limits(i));
  return r;
}

DistributionResult fitLimits(const kin::ActuatorVector& tau_m, const kin::ActuatorVector& p,
                             const NullBasis& N, const kin::ActuationJacobianT& GT,
                             const kin::ActuatorVector& limits, kin::ActuatorVector& tau) noexcept {
  DistributionResult r;
  const Eigen::Index nu = tau_m.size();
  tau = tau_m + p;
  bool within = true;
  for (Eigen::Index i = 0; i < nu; ++i) within = within && std::fabs(tau(i)) <= limits(i);
  if (within) return r;
  // Redistribute through null(G): the least ||beta|| with |tau_0 + N beta| <= L.
  NullCoefficients beta;
  QpResult q = nullSpaceCorrection(tau, N, limits, beta);
  r.iterations = q.iterations;
  r.qp = q.status;
  if (q.status == QpStatus::kOptimal) {
    r.status = Status::kRedistributed;
  } else {
    // No distribution within the limits: the largest feasible fraction of the motion
    // torque (LP duality, null_space_qp.hpp), the preload kept in null(G) and the null
    // component the least correction of it at s* tau_m.
    r.status = Status::kSaturated;
    r.scale = motionScale(GT, tau_m, limits);
    tau = r.scale * tau_m + p;
    q = nullSpaceCorrection(tau, N, limits, beta);
    r.iterations += q.iterations;
    r.qp = q.status;
    // At s* the feasible set is a point or a face: kInfeasible here is rounding, and the
    // last iterate is within it (the clamp below removes the rest).
  }
  if (q.status != QpStatus::kInvalidInput) tau.noalias() += N * beta;
  r.alpha = beta.size() > 0 ? beta(0) : 0.0;
  r.correction = beta.norm();
  for (Eigen::Index i = 0; i < nu; ++i) tau(i) = std::clamp(tau(i), -limits(i), limits(i));
  return r;
}

int nullSpaceBasis(const kin::ActuationJacobianT& GT, const kin::ForwardMap& G_tilde,
                   const kin::ActuatorVector& prev_first,
                   kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>& basis) noexcept {
  const auto nu = static_cast<int>(GT.rows());
  const int dim = nu - 2;
  if (dim <= 0) {
    basis.resize(nu, 0);
    return 0;
  }
  basis.resize(nu, dim);
  if (nu == 3) {
    // n = g_1 x g_2: orthogonal to both columns of G^T, i.e. G n = 0.
    const Eigen::Vector3d g1 = GT.col(0).head<3>();
    const Eigen::Vector3d g2 = GT.col(1).head<3>();
    const Eigen::Vector3d c = g1.cross(g2);
    basis.col(0) = c / c.norm();
    return 1;
  }
  // Gram-Schmidt on the columns of the null-space projector I - G^T G~ (eq. 4).
  int found = 0;
  for (int j = 0; j < nu && found < dim; ++j) {
    kin::ActuatorVector col = -GT * G_tilde.col(j);
    col(j) += 1.0;
    for (int k = 0; k < found; ++k) col -= basis.col(k).dot(col) * basis.col(k);
    const double norm = col.norm();
    if (norm > 1e-6) basis.col(found++) = col / norm;
  }
  if (found < dim) basis.rightCols(dim - found).setZero();
  if (prev_first.size() == nu && basis.col(0).dot(prev_first) < 0.0) basis.col(0) *= -1.0;
  return found;
}

TorqueDistributor::TorqueDistributor(const kin::ActuatorVector& limits,
                                     const PreloadConfig& preload)
    : limits_(limits), preload_(preload) {
  for (Eigen::Index i = 0; i < limits.size(); ++i) {
    if (!(limits(i) > 0.0)) throw std::invalid_argument("torque limits must be positive");
  }
  if (preload.v.size() != 0 && preload.v.size() != limits.size()) {
    throw std::invalid_argument("the preload vector has " + std::to_string(preload.v.size()) +
                                " entries for " + std::to_string(limits.size()) + " actuators");
  }
  if (preload.v.size() != 0 && !preload.v.allFinite()) {
    throw std::invalid_argument("the preload vector must be finite");
  }
  if (!(preload.min_torque >= 0.0) || !std::isfinite(preload.min_torque)) {
    throw std::invalid_argument("the minimum preload torque must be non-negative");
  }
  if (preload.sign != 1 && preload.sign != -1) {
    throw std::invalid_argument("the preload sign must be +1 or -1");
  }
  n_.resize(0);
  tau0_.setZero(limits.size());
  p_.setZero(limits.size());
}

kin::ActuatorVector TorqueDistributor::driveLimits(const model::Mechanism& m) {
  kin::ActuatorVector L(static_cast<Eigen::Index>(m.actuated.size()));
  for (std::size_t k = 0; k < m.actuated.size(); ++k) {
    const model::Drive* d = m.driveFor(m.actuated[k]);
    L(static_cast<Eigen::Index>(k)) = d != nullptr ? d->torque_limit : kInf;
  }
  return L;
}

DistributionResult TorqueDistributor::distribute(const kin::ActuationJacobianT& GT,
                                                 const kin::ForwardMap& G_tilde,
                                                 const kin::ActuatorVector& tau_motion,
                                                 kin::ActuatorVector& tau_a) noexcept {
  const int dim = nullSpaceBasis(GT, G_tilde, n_, basis_);
  if (dim == 0) {
    n_.resize(0);
    return fitLimits(tau_motion, 0.0, n_, limits_, tau_a);
  }
  n_ = basis_.col(0) * static_cast<double>(preload_.sign);
  // tau_0 = tau_m + (I - G^T (G G^T)^-1 G) v   (eq. 4); its part along n is the coefficient c.
  tau0_ = tau_motion;
  double c = 0.0;
  if (preload_.v.size() == tau_motion.size()) {
    kin::splitMinimalNorm(GT, G_tilde, preload_.v, v_range_, v_null_);
    c = n_.dot(v_null_);
    tau0_ += v_null_ - c * n_;
  }
  double coefficient = c;
  if (preload_.min_torque > 0.0) {
    // Smallest beta >= 0 with sign(n_i) (tau0_i + beta n_i) >= tau_min for every drive.
    double beta = 0.0;
    for (Eigen::Index i = 0; i < tau0_.size(); ++i) {
      if (std::fabs(n_(i)) < kPreloadComponent) continue;
      const double sgn = n_(i) > 0.0 ? 1.0 : -1.0;
      beta = std::max(beta, (preload_.min_torque - sgn * tau0_(i)) / std::fabs(n_(i)));
    }
    coefficient = std::max(c, beta);
  }
  if (dim == 1) return fitLimits(tau0_, coefficient, n_, limits_, tau_a);  // closed form
  // d > 1: the requested preload p = v_null + (coefficient - c) n, all in null(G).
  p_ = tau0_ - tau_motion;
  p_ += coefficient * n_;
  N_ = basis_.leftCols(dim);
  N_.col(0) = n_;  // the signed first vector: alpha is reported along n
  DistributionResult r = fitLimits(tau_motion, p_, N_, GT, limits_, tau_a);
  r.preload = coefficient;
  return r;
}

}  // namespace pkm::ctl
