// The null-space QP and the motion scaling of null_space_qp.hpp for d = 1, 2, 3 against two
// independent brute forces over seeded random and deliberately degenerate cases:
//  - the QP: every active set of at most d of the 2 nu limit constraints (one side per
//    drive), its equality-constrained least-norm solution, kept when feasible; the least
//    norm of those is the optimum (the optimum is such a solution, KKT + Caratheodory);
//  - the scaling: every vertex of the polytope in (s, beta) (d + 1 of the 2 nu + 2
//    constraints active), kept when feasible; the largest s of those is the LP optimum.
// For d = 1 the general fitLimits must agree with the closed form of torque_distribution.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/LU>

#include "pkm/control/null_space_qp.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/kinematics/actuation.hpp"

namespace pkm::ctl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Small = kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>;
using SmallVec = kin::BoundedVector<kin::kMaxJoints>;

struct Case {
  kin::ActuationJacobianT GT;
  NullBasis N;
  kin::ActuatorVector L, tau_m, p;
};

double maxViolation(const kin::ActuatorVector& tau, const kin::ActuatorVector& L) {
  double v = 0.0;
  for (Eigen::Index i = 0; i < tau.size(); ++i) {
    if (std::isfinite(L(i))) v = std::max(v, std::fabs(tau(i)) - L(i));
  }
  return v;
}

// Brute force of min ||beta|| s.t. |tau0 + N beta| <= L (+ tol). False when infeasible.
bool bruteForceQp(const kin::ActuatorVector& tau0, const NullBasis& N, const kin::ActuatorVector& L,
                  double tol, SmallVec& best) {
  const int nu = static_cast<int>(tau0.size());
  const int d = static_cast<int>(N.cols());
  int combos = 1;
  for (int i = 0; i < nu; ++i) combos *= 3;
  double best_norm = kInf;
  for (int code = 0; code < combos; ++code) {
    // Drive i: 0 free, 1 at +L_i, 2 at -L_i.
    int rest = code, k = 0;
    Small A(d, d);  // the active normals (columns), k of them
    SmallVec b(d);
    bool ok = true;
    for (int i = 0; i < nu && ok; ++i, rest /= 3) {
      const int side = rest % 3;
      if (side == 0) continue;
      ok = std::isfinite(L(i)) && k < d;
      if (!ok) break;
      A.col(k) = N.row(i).transpose();
      b(k) = (side == 1 ? L(i) : -L(i)) - tau0(i);
      ++k;
    }
    if (!ok) continue;
    SmallVec beta = SmallVec::Zero(d);
    if (k > 0) {
      // Least norm on {A_k^T beta = b_k}: beta = A_k (A_k^T A_k)^-1 b_k.
      const Small Ak = A.leftCols(k);
      const SmallVec bk = b.head(k);
      const Small AtA = Ak.transpose() * Ak;
      Eigen::FullPivLU<Small> lu(AtA);
      if (lu.rank() < k) continue;
      const SmallVec w = lu.solve(bk);
      beta = Ak * w;
      if ((Ak.transpose() * beta - bk).cwiseAbs().maxCoeff() > 1e-9) continue;
    }
    const kin::ActuatorVector tau = tau0 + N * beta;
    if (maxViolation(tau, L) > tol) continue;
    if (beta.norm() < best_norm) {
      best_norm = beta.norm();
      best = beta;
    }
  }
  return std::isfinite(best_norm);
}

// The LP max s in [0,1] s.t. |s tau_m + p + N beta| <= L, by enumerating vertices in
// (s, beta). NaN when no vertex (the feasible set has a line: not generated here).
double bruteForceScale(const kin::ActuatorVector& tau_m, const kin::ActuatorVector& p,
                       const NullBasis& N, const kin::ActuatorVector& L) {
  const int nu = static_cast<int>(tau_m.size());
  const int d = static_cast<int>(N.cols());
  const int n = d + 1;
  // Rows c^T (s, beta) <= h.
  Small C(2 * nu + 2, n);
  SmallVec h(2 * nu + 2);
  int rows = 0;
  for (int i = 0; i < nu; ++i) {
    if (!std::isfinite(L(i))) continue;
    C(rows, 0) = tau_m(i);
    C.block(rows, 1, 1, d) = N.row(i);
    h(rows++) = L(i) - p(i);
    C(rows, 0) = -tau_m(i);
    C.block(rows, 1, 1, d) = -N.row(i);
    h(rows++) = L(i) + p(i);
  }
  C.row(rows).setZero();
  C(rows, 0) = -1.0;
  h(rows++) = 0.0;
  C.row(rows).setZero();
  C(rows, 0) = 1.0;
  h(rows++) = 1.0;
  double best = std::nan("");
  for (unsigned mask = 0; mask < (1u << rows); ++mask) {
    if (__builtin_popcount(mask) != n) continue;
    Small M(n, n);
    SmallVec rhs(n);
    int k = 0;
    for (int r = 0; r < rows; ++r) {
      if ((mask >> r) & 1u) {
        M.row(k) = C.row(r).head(n);
        rhs(k++) = h(r);
      }
    }
    Eigen::FullPivLU<Small> lu(M);
    if (lu.rank() < n) continue;
    const SmallVec y = lu.solve(rhs);
    bool feasible = true;
    for (int r = 0; r < rows && feasible; ++r) {
      feasible = C.row(r).head(n).dot(y) <= h(r) + 1e-9 * (1.0 + std::fabs(h(r)));
    }
    if (feasible && !(y(0) <= best)) best = y(0);
  }
  return best;
}

// Random data for d = nu - 2. Degenerate variants: integer G^T entries (zero null-vector
// entries, ties), limits and torques on a coarse grid (exactly at a limit), one drive with an
// infinite limit.
bool randomCase(std::mt19937& rng, int d, bool degenerate, Case& c) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> ul(0.5, 5.0);
  std::uniform_int_distribution<int> ui(-1, 2);
  const int nu = d + 2;
  c.GT.resize(nu, 2);
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < 2; ++j) c.GT(i, j) = degenerate ? ui(rng) : nd(rng);
  }
  kin::ForwardMap Gt;
  if (kin::forwardMap(c.GT, Gt) != kin::Status::kOk) return false;
  if (nullSpaceBasis(c.GT, Gt, kin::ActuatorVector(), c.N) != d) return false;
  // Round the basis entries that are zero in exact arithmetic (integer G^T) to zero.
  for (Eigen::Index k = 0; k < c.N.size(); ++k) {
    if (std::fabs(c.N.data()[k]) < 1e-13) c.N.data()[k] = 0.0;
  }
  c.L.resize(nu);
  c.tau_m.resize(nu);
  for (int i = 0; i < nu; ++i) {
    c.L(i) = degenerate ? std::round(2.0 * ul(rng)) / 2.0 : ul(rng);
    const double t = 1.5 * c.L(i) * u(rng);
    c.tau_m(i) = degenerate ? std::round(2.0 * t) / 2.0 : t;
  }
  if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) < 0.15) {
    c.L(std::uniform_int_distribution<int>(0, nu - 1)(rng)) = kInf;
  }
  SmallVec coef(d);
  for (int k = 0; k < d; ++k) coef(k) = 1.5 * u(rng);
  // Degenerate: half of them without preload, so that tau_0 = tau_m lies on the grid of the
  // limits (drives exactly at their limit).
  if (degenerate && u(rng) < 0.0) coef.setZero();
  c.p = c.N * coef;
  // The finite-limit rows of N keep rank d (the vertex enumeration needs a bounded polytope).
  Small F(nu, d);
  int rows = 0;
  for (int i = 0; i < nu; ++i) {
    if (std::isfinite(c.L(i))) F.row(rows++) = c.N.row(i);
  }
  F.conservativeResize(rows, d);
  return Eigen::FullPivLU<Small>(F).rank() == d;
}

// The magnitude of the limits and torques of a case (finite limits only), for tolerances.
double problemScale(const Case& c) {
  double m = 1.0;
  for (Eigen::Index i = 0; i < c.L.size(); ++i) {
    if (std::isfinite(c.L(i))) m = std::max(m, c.L(i));
  }
  return m + (c.tau_m + c.p).cwiseAbs().maxCoeff();
}

struct Tally {
  int feasible = 0, redistributed = 0, saturated = 0, max_iterations = 0;
};

void checkCases(int d, unsigned seed, int count, Tally& t) {
  std::mt19937 rng(seed);
  int made = 0;
  for (int attempt = 0; made < count && attempt < 10 * count; ++attempt) {
    Case c;
    if (!randomCase(rng, d, attempt % 4 == 0, c)) continue;
    ++made;
    const kin::ActuatorVector tau0 = c.tau_m + c.p;
    const double scale = problemScale(c);
    NullCoefficients beta;
    const QpResult q = nullSpaceCorrection(tau0, c.N, c.L, beta);
    t.max_iterations = std::max(t.max_iterations, q.iterations);
    ASSERT_NE(q.status, QpStatus::kIterationLimit) << "d " << d << " case " << attempt;
    ASSERT_NE(q.status, QpStatus::kInvalidInput);
    SmallVec brute;
    const bool feasible = bruteForceQp(tau0, c.N, c.L, 1e-9 * scale, brute);
    if (q.status == QpStatus::kOptimal) {
      ASSERT_TRUE(feasible) << "d " << d << " case " << attempt;
      ++t.feasible;
      // Within the limits, and the least correction: the unique minimiser.
      EXPECT_LE(maxViolation(tau0 + c.N * beta, c.L), 1e-10 * scale) << "case " << attempt;
      EXPECT_NEAR(beta.norm(), brute.norm(), 1e-9 * scale) << "d " << d << " case " << attempt;
      EXPECT_LT((beta - brute).norm(), 1e-6 * scale) << "d " << d << " case " << attempt;
      if (maxViolation(tau0, c.L) <= 0.0) {
        EXPECT_EQ(q.iterations, 0);  // already feasible: no correction
        EXPECT_EQ(beta.norm(), 0.0);
      }
      EXPECT_GE(motionScale(c.GT, c.tau_m, c.L), 1.0 - 1e-12);
    } else {
      ASSERT_EQ(q.status, QpStatus::kInfeasible);
      // No beta within the limits (up to the tolerance of a nearly empty set).
      SmallVec dummy;
      EXPECT_FALSE(bruteForceQp(tau0, c.N, c.L, -1e-9 * scale, dummy))
          << "d " << d << " case " << attempt;
      ++t.saturated;
      const double s = motionScale(c.GT, c.tau_m, c.L);
      const double s_lp = bruteForceScale(c.tau_m, c.p, c.N, c.L);
      ASSERT_FALSE(std::isnan(s_lp));
      EXPECT_NEAR(s, s_lp, 1e-9) << "d " << d << " case " << attempt;
      // fitLimits at s*: within the limits, G tau = s* G tau_m, the least correction at s*.
      kin::ActuatorVector tau;
      const DistributionResult r = fitLimits(c.tau_m, c.p, c.N, c.GT, c.L, tau);
      EXPECT_EQ(r.status, Status::kSaturated);
      EXPECT_EQ(r.scale, s);
      EXPECT_LE(maxViolation(tau, c.L), 0.0);
      EXPECT_LT((c.GT.transpose() * (tau - s * c.tau_m)).norm(), 1e-9 * scale * c.GT.norm());
      SmallVec at_s;
      const kin::ActuatorVector tau_s = s * c.tau_m + c.p;
      ASSERT_TRUE(bruteForceQp(tau_s, c.N, c.L, 1e-8 * scale, at_s)) << "case " << attempt;
      EXPECT_NEAR(r.correction, at_s.norm(), 1e-6 * scale) << "d " << d << " case " << attempt;
    }
    if (q.status == QpStatus::kOptimal && q.iterations > 0) ++t.redistributed;
  }
  ASSERT_EQ(made, count);
}

class NullSpaceQpBruteForce : public ::testing::TestWithParam<int> {};

TEST_P(NullSpaceQpBruteForce, OptimumAndScaleMatch) {
  const int d = GetParam();
  Tally t;
  checkCases(d, 100u + static_cast<unsigned>(d), d == 3 ? 1500 : 2500, t);
  // Every branch is covered many times.
  EXPECT_GT(t.feasible - t.redistributed, 100);
  EXPECT_GT(t.redistributed, 200);
  EXPECT_GT(t.saturated, 100);
  // Far below the hard bound.
  EXPECT_LE(t.max_iterations, 4 * (d + 2));
  RecordProperty("max_iterations", t.max_iterations);
  std::printf("d = %d: %d feasible (%d redistributed), %d saturated, max %d iterations\n", d,
              t.feasible, t.redistributed, t.saturated, t.max_iterations);
}

INSTANTIATE_TEST_SUITE_P(Redundancy, NullSpaceQpBruteForce, ::testing::Values(1, 2, 3));

// d = 1: the general solver reproduces the closed form of fitLimits (interval, pairwise s*).
TEST(NullSpaceQp, OneDegreeMatchesTheClosedForm) {
  std::mt19937 rng(77);
  int cases = 0, saturated = 0, redistributed = 0, ties = 0;
  for (int attempt = 0; cases < 3000; ++attempt) {
    Case c;
    if (!randomCase(rng, 1, attempt % 4 == 0, c)) continue;
    ++cases;
    const kin::ActuatorVector n = c.N.col(0);
    const double coefficient = n.dot(c.p);
    kin::ActuatorVector tau_closed, tau_general;
    const DistributionResult a = fitLimits(c.tau_m, coefficient, n, c.L, tau_closed);
    const DistributionResult b = fitLimits(c.tau_m, c.p, c.N, c.GT, c.L, tau_general);
    // The same decision, except at a tie: s* = 1 with a feasible set of one point, which
    // the interval arithmetic may find empty by rounding and the QP within its tolerance.
    if (a.status != b.status) {
      ++ties;
      EXPECT_NEAR(a.scale, 1.0, 1e-12) << "case " << attempt;
      EXPECT_NEAR(b.scale, 1.0, 1e-12) << "case " << attempt;
    } else {
      EXPECT_NEAR(a.scale, b.scale, 1e-12) << "case " << attempt;
      EXPECT_NEAR(a.alpha, b.alpha, 1e-9) << "case " << attempt;
    }
    EXPECT_LT((tau_closed - tau_general).cwiseAbs().maxCoeff(), 1e-9) << "case " << attempt;
    EXPECT_NEAR(feasibleScale(c.tau_m, n, c.L), motionScale(c.GT, c.tau_m, c.L), 1e-12);
    saturated += a.status == Status::kSaturated;
    redistributed += a.status == Status::kRedistributed;
  }
  EXPECT_GT(saturated, 300);
  EXPECT_GT(redistributed, 300);
  EXPECT_LE(ties, 5);
}

TEST(NullSpaceQp, DegenerateCases) {
  // nu = 4 with drive 0 alone along the first axis of X: e_0 in range(G^T), so the null
  // space does not move drive 0 (zero row of N).
  kin::ActuationJacobianT GT(4, 2);
  GT << 1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 2.0;
  kin::ForwardMap Gt;
  ASSERT_EQ(kin::forwardMap(GT, Gt), kin::Status::kOk);
  NullBasis N;
  ASSERT_EQ(nullSpaceBasis(GT, Gt, kin::ActuatorVector(), N), 2);
  EXPECT_LT(N.row(0).norm(), 1e-12);
  kin::ActuatorVector L(4), tau0(4), tau;
  L << 1.0, 1.0, 1.0, kInf;
  NullCoefficients beta;
  // Drive 0 over its limit: no null component helps.
  tau0 << 1.5, 0.0, 0.0, 0.0;
  EXPECT_EQ(nullSpaceCorrection(tau0, N, L, beta).status, QpStatus::kInfeasible);
  DistributionResult r = fitLimits(tau0, kin::ActuatorVector::Zero(4), N, GT, L, tau);
  EXPECT_EQ(r.status, Status::kSaturated);
  EXPECT_NEAR(r.scale, 1.0 / 1.5, 1e-15);
  EXPECT_NEAR(tau(0), 1.0, 1e-15);
  // Exactly at the limits, and an infinite limit with a large torque: nothing to do.
  tau0 << 1.0, -1.0, 1.0, 1e9;
  QpResult q = nullSpaceCorrection(tau0, N, L, beta);
  EXPECT_EQ(q.status, QpStatus::kOptimal);
  EXPECT_EQ(q.iterations, 0);
  EXPECT_EQ(beta.norm(), 0.0);
  r = fitLimits(tau0, kin::ActuatorVector::Zero(4), N, GT, L, tau);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_TRUE(tau == tau0);
  // Drives 1 and 2 over their limits, the null space relieves them through drive 3
  // (unlimited): exact redistribution.
  tau0 << 0.5, 3.0, -3.0, 0.0;
  q = nullSpaceCorrection(tau0, N, L, beta);
  ASSERT_EQ(q.status, QpStatus::kOptimal);
  const kin::ActuatorVector out = tau0 + N * beta;
  EXPECT_LE(maxViolation(out, L), 1e-12);
  EXPECT_LT((GT.transpose() * (out - tau0)).norm(), 1e-12);
  SmallVec brute;
  ASSERT_TRUE(bruteForceQp(tau0, N, L, 1e-12, brute));
  EXPECT_NEAR(beta.norm(), brute.norm(), 1e-12);
  // Every limit infinite: always feasible, scale 1.
  L.setConstant(kInf);
  tau0 << 1e3, -1e3, 1e3, 1e3;
  EXPECT_EQ(nullSpaceCorrection(tau0, N, L, beta).iterations, 0);
  EXPECT_EQ(motionScale(GT, tau0, L), 1.0);
  // Invalid input.
  L.setConstant(1.0);
  L(2) = 0.0;
  EXPECT_EQ(nullSpaceCorrection(tau0, N, L, beta).status, QpStatus::kInvalidInput);
  L(2) = 1.0;
  tau0(1) = std::nan("");
  EXPECT_EQ(nullSpaceCorrection(tau0, N, L, beta).status, QpStatus::kInvalidInput);
}

// The distributor with d = 2 and d = 3: motion kept exactly when redistributed, limits
// always held, the generalized force direction kept when saturated.
TEST(NullSpaceQp, DistributorForHigherRedundancy) {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  int redistributed = 0, saturated = 0;
  for (int nu : {4, 5}) {
    PreloadConfig pc;
    pc.v.resize(nu);
    for (int i = 0; i < nu; ++i) pc.v(i) = 0.5 * nd(rng);
    pc.min_torque = 0.2;
    const kin::ActuatorVector L = kin::ActuatorVector::Constant(nu, 2.0);
    TorqueDistributor dist(L, pc);
    for (int k = 0; k < 300; ++k) {
      kin::ActuationJacobianT GT(nu, 2);
      for (int i = 0; i < nu; ++i) GT.row(i) << nd(rng), nd(rng);
      kin::ForwardMap Gt;
      ASSERT_EQ(kin::forwardMap(GT, Gt), kin::Status::kOk);
      kin::ActuatorVector tau_m(nu), tau;
      for (int i = 0; i < nu; ++i) tau_m(i) = 1.5 * nd(rng);
      const DistributionResult r = dist.distribute(GT, Gt, tau_m, tau);
      EXPECT_LE(maxViolation(tau, L), 0.0);
      if (r.status == Status::kSaturated) {
        ++saturated;
        EXPECT_LT((GT.transpose() * (tau - r.scale * tau_m)).norm(), 1e-9);
        EXPECT_LT(r.scale, 1.0);
      } else {
        redistributed += r.status == Status::kRedistributed;
        EXPECT_LT((GT.transpose() * (tau - tau_m)).norm(), 1e-9);  // eq. 2: G tau kept
      }
    }
  }
  EXPECT_GT(redistributed, 50);
  EXPECT_GT(saturated, 50);
}

}  // namespace
}  // namespace pkm::ctl
