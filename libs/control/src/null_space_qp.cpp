#include "pkm/control/null_space_qp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pkm::ctl {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kViolationTol = 1e-12;   // relative to the constraint scale
constexpr double kDependentTol = 1e-10;   // ||z|| below this times ||n_p||: n_p in span(N_A)
constexpr double kMultiplierTol = 1e-14;  // r_j above this (relative) blocks

using Coeff = kin::BoundedVector<kin::kMaxJoints>;
using Square = kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>;

// Constraint j of drive i = j / 2: upper (j even) -a_i^T beta >= -(L_i - tau0_i), lower (j odd)
// a_i^T beta >= -L_i - tau0_i, with a_i the row i of N. n_j = -a_i or +a_i.
struct Constraints {
  const kin::ActuatorVector& tau0;
  const NullBasis& N;
  const kin::ActuatorVector& L;

  double sign(int j) const { return (j % 2 == 0) ? -1.0 : 1.0; }
  // s_j(beta) = n_j^T beta - b_j, given a_i^T beta.
  double slack(int j, double a_beta) const {
    const int i = j / 2;
    return (j % 2 == 0) ? (L(i) - tau0(i)) - a_beta : a_beta + L(i) + tau0(i);
  }
};

// Thin QR of the active normals (d x q) by modified Gram-Schmidt, applied twice: Q1 (d x q)
// orthonormal, R (q x q) upper triangular with N_A = Q1 R. q <= d <= kMaxJoints.
void factorise(const Square& NA, int q, Square& Q1, Square& R) noexcept {
  const Eigen::Index d = NA.rows();
  Q1.resize(d, q);
  R.setZero(q, q);
  for (int k = 0; k < q; ++k) {
    Coeff v = NA.col(k);
    for (int pass = 0; pass < 2; ++pass) {
      for (int l = 0; l < k; ++l) {
        const double c = Q1.col(l).dot(v);
        R(l, k) += c;
        v -= c * Q1.col(l);
      }
    }
    R(k, k) = v.norm();
    Q1.col(k) = v / R(k, k);
  }
}

}  // namespace

const char* toString(QpStatus s) {
  switch (s) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kIterationLimit:
      return "iteration limit";
    case QpStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown";
}

QpResult nullSpaceCorrection(const kin::ActuatorVector& tau0, const NullBasis& N,
                             const kin::ActuatorVector& limits, NullCoefficients& beta) noexcept {
  QpResult res;
  const Eigen::Index nu = tau0.size();
  const Eigen::Index d = N.cols();
  beta.setZero(d);
  if (N.rows() != nu || limits.size() != nu || d < 1 || !tau0.allFinite() || !N.allFinite()) {
    res.status = QpStatus::kInvalidInput;
    return res;
  }
  const Constraints c{tau0, N, limits};
  // Scale of the constraints: violations below kViolationTol * scale are rounding.
  double scale = 0.0;
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (std::isnan(limits(i)) || !(limits(i) > 0.0)) {
      res.status = QpStatus::kInvalidInput;
      return res;
    }
    if (std::isfinite(limits(i))) scale = std::max(scale, limits(i) + std::fabs(tau0(i)));
  }
  const double tol = kViolationTol * std::max(scale, 1.0);

  // Working storage: the active set (constraint indices, in the order added), its normals,
  // their multipliers u, and the QR of the normals.
  std::array<int, kin::kMaxJoints> act{};
  std::array<bool, 2 * kin::kMaxJoints> is_active{};
  int q = 0;
  Square NA(d, d), Q1, R;
  Coeff u(d), a_beta(nu), np(d), z(d), r(d), Qtn(d);

  auto normal = [&](int j, Coeff& out) { out = c.sign(j) * N.row(j / 2).transpose(); };
  auto refactor = [&] {
    for (int k = 0; k < q; ++k) {
      Coeff col;
      normal(act[static_cast<std::size_t>(k)], col);
      NA.col(k) = col;
    }
    factorise(NA, q, Q1, R);
  };
  auto drop = [&](int k) {
    is_active[static_cast<std::size_t>(act[static_cast<std::size_t>(k)])] = false;
    for (int l = k; l + 1 < q; ++l) {
      act[static_cast<std::size_t>(l)] = act[static_cast<std::size_t>(l + 1)];
      u(l) = u(l + 1);
    }
    --q;
    refactor();
  };

  for (;;) {
    // Step 1: the most violated inactive constraint (ties: lowest index).
    a_beta.noalias() = N * beta;
    int p = -1;
    double worst = -tol;
    for (Eigen::Index i = 0; i < nu; ++i) {
      if (!std::isfinite(limits(i))) continue;
      for (int side = 0; side < 2; ++side) {
        const int j = 2 * static_cast<int>(i) + side;
        if (is_active[static_cast<std::size_t>(j)]) continue;
        const double s = c.slack(j, a_beta(i));
        if (s < worst) {
          worst = s;
          p = j;
        }
      }
    }
    res.active = q;
    if (p < 0) {
      res.status = QpStatus::kOptimal;
      return res;
    }
    normal(p, np);
    double u_p = 0.0;  // the multiplier of p while it is being added
    // Step 2: partial steps until p is active (full step) or the set is shown empty.
    for (;;) {
      if (res.iterations >= kNullSpaceQpMaxIterations) {
        res.status = QpStatus::kIterationLimit;
        return res;
      }
      ++res.iterations;
      // z = (I - Q1 Q1^T) n_p (twice, for orthogonality), r = R^-1 Q1^T n_p = N_A^+ n_p.
      z = np;
      Qtn.setZero(q);
      for (int pass = 0; pass < 2; ++pass) {
        for (int l = 0; l < q; ++l) {
          const double cl = Q1.col(l).dot(z);
          Qtn(l) += cl;
          z -= cl * Q1.col(l);
        }
      }
      r.resize(q);
      for (int l = q - 1; l >= 0; --l) {
        double v = Qtn(l);
        for (int m = l + 1; m < q; ++m) v -= R(l, m) * r(m);
        r(l) = v / R(l, l);
      }
      const bool dependent = z.norm() <= kDependentTol * np.norm();
      // Partial step length t1: the first active multiplier to reach zero.
      double t1 = kInf;
      int k_drop = -1;
      const double r_tol =
          kMultiplierTol * std::max(1.0, r.size() > 0 ? r.cwiseAbs().maxCoeff() : 0.0);
      for (int l = 0; l < q; ++l) {
        if (r(l) > r_tol) {
          const double ratio = std::max(u(l), 0.0) / r(l);
          if (ratio < t1) {
            t1 = ratio;
            k_drop = l;
          }
        }
      }
      // Full step length t2: s_p becomes zero.
      const double a_b = N.row(p / 2).dot(beta);
      const double sp = c.slack(p, a_b);
      const double t2 = dependent ? kInf : -sp / z.squaredNorm();
      if (!std::isfinite(t1) && !std::isfinite(t2)) {
        res.status = QpStatus::kInfeasible;  // p cannot hold together with A
        res.active = q;
        return res;
      }
      if (!std::isfinite(t2)) {
        // Dual step only: shift the multipliers, drop the blocking constraint.
        for (int l = 0; l < q; ++l) u(l) -= t1 * r(l);
        u_p += t1;
        drop(k_drop);
        continue;
      }
      const double t = std::min(t1, t2);
      beta += t * z;
      for (int l = 0; l < q; ++l) u(l) -= t * r(l);
      u_p += t;
      if (t2 <= t1) {
        // Full step: p joins the active set.
        act[static_cast<std::size_t>(q)] = p;
        is_active[static_cast<std::size_t>(p)] = true;
        u(q) = u_p;
        ++q;
        refactor();
        break;
      }
      drop(k_drop);  // partial step: s_p(beta) < 0 still (t1 < t2)
    }
  }
}

double motionScale(const kin::ActuationJacobianT& GT, const kin::ActuatorVector& tau_m,
                   const kin::ActuatorVector& limits) noexcept {
  const Eigen::Index nu = tau_m.size();
  if (GT.rows() != nu || limits.size() != nu || !tau_m.allFinite()) return 0.0;
  // The dual line: y = G^T w with (G tau_m)^T w = 1, i.e. w = w0 + t w_perp.
  const Eigen::Vector2d f = GT.transpose() * tau_m;  // G tau_m, the generalized force
  const double f2 = f.squaredNorm();
  if (!(f2 > 0.0)) return 1.0;  // tau_m in null(G): any fraction is as feasible as none
  const Eigen::Vector2d w0 = f / f2;
  const Eigen::Vector2d wp(-f.y(), f.x());
  kin::ActuatorVector y0(nu), e(nu);
  y0.noalias() = GT * w0;
  e.noalias() = GT * wp;
  const double y_scale = std::max(y0.cwiseAbs().maxCoeff(), e.cwiseAbs().maxCoeff());
  // sum_i L_i |y_i| at y = y0 + t e (an infinite-limit drive contributes only where y_i = 0).
  auto cost = [&](double t) {
    double sum = 0.0;
    double y_max = 0.0;
    for (Eigen::Index i = 0; i < nu; ++i) y_max = std::max(y_max, std::fabs(y0(i) + t * e(i)));
    for (Eigen::Index i = 0; i < nu; ++i) {
      const double yi = std::fabs(y0(i) + t * e(i));
      if (std::isfinite(limits(i))) {
        sum += limits(i) * yi;
      } else if (yi > 1e-12 * y_max) {
        return kInf;
      }
    }
    return sum;
  };
  double s = std::min(1.0, cost(0.0));
  for (Eigen::Index k = 0; k < nu; ++k) {
    if (std::fabs(e(k)) <= 1e-14 * y_scale) continue;
    s = std::min(s, cost(-y0(k) / e(k)));  // the breakpoint y_k = 0
  }
  return std::max(0.0, s);
}

}  // namespace pkm::ctl
