#pragma once
// The two small problems of the torque distribution over null(G) (torque_distribution.hpp,
// paper eq. 2-4) for any degree of redundancy d = nu - 2, solved exactly, allocation-free and
// in a bounded number of steps.
//
//  1. The null-space correction (a strictly convex QP in beta in R^d):
//        minimise   ||N beta||^2 = ||beta||^2          (N: orthonormal basis of null(G))
//        subject to |tau_0,i + (N beta)_i| <= L_i      (2 nu linear inequalities)
//     tau = tau_0 + N beta keeps the generalized force G tau = G tau_0 (G N = 0, eq. 2) and
//     the requested preload as nearly as the limits allow. Solved by the dual active-set
//     method of Goldfarb and Idnani (Math. Programming 27, 1983; for the active-set family
//     see Nocedal & Wright, Numerical Optimization, 2nd ed., ch. 16, §16.5 for the primal
//     method), specialised to the identity Hessian: the start is the unconstrained minimum
//     beta = 0 (no phase 1), and an empty feasible set is detected, not assumed away.
//
//  2. The motion scaling (an LP in (s, beta)):
//        maximise s in [0, 1]  subject to  exists beta: |s tau_m,i + p_i + (N beta)_i| <= L_i
//     for a preload p in null(G). p is absorbed by beta, so only G tau_m matters. By LP
//     duality s* = min(1, min { sum_i L_i |y_i| : y in range(G^T), y^T tau_m = 1 }) (the dual
//     variables are y = G^T w, w in R^2, one linear condition: a line). The dual objective is
//     convex and piecewise linear on that line, so its minimum lies at a breakpoint y_k = 0:
//     s* is the least of nu + 1 closed-form candidates (d = 1: today's pairwise formula).
//
// Termination of 1 (H = I; constraints s_j(beta) = n_j^T beta - b_j >= 0, j < 2 nu):
//  - The method keeps an S-pair (beta, A): A a linearly independent set of constraints,
//    all holding with equality, beta the minimiser of ||beta||^2 on {s_j = 0, j in A}, with
//    multipliers u >= 0: beta = N_A u. A violated constraint p is added by steps along
//    z = (I - N_A N_A^+) n_p (the projection of n_p off the active normals) and, in the
//    multipliers, along (-N_A^+ n_p, 1); meanwhile beta = N_A u + u_p n_p with u_p >= 0.
//  - As z is orthogonal to N_A, z^T beta = u_p ||z||^2 >= 0, and a step of length t raises
//    the objective ||beta||^2 / 2 by t ||z||^2 (u_p + t / 2) >= 0. A full step (p becomes
//    active) has t2 = -s_p(beta) / ||z||^2 > 0: the increase is strict.
//  - A partial step (an active multiplier reaches 0 first) drops one constraint and does not
//    lower the objective; at most |A| <= d of them come before the next full step, because
//    when A is empty z = n_p and nothing blocks (n_p = 0: the case below).
//  - When z = 0 and no multiplier blocks (every r_j <= 0), the feasible set is empty: then
//    n_p = N_A r, the active constraints hold with equality at beta, so
//    s_p(beta) = sum_j r_j b_j - b_p < 0, and any feasible point x (n_j^T x >= b_j, r_j <= 0)
//    has n_p^T x = sum_j r_j n_j^T x <= sum_j r_j b_j < b_p: p is violated. The solver stops
//    with kInfeasible.
//  - After each full step beta is the minimiser on the affine set of the new A, so it is a
//    function of A alone; the objective strictly increases from one full step to the next,
//    hence no A repeats (no cycling, whatever the choice of p and of the dropped constraint).
//    There are at most M = sum_{k<=d} C(nu, k) 2^k such sets (at most one side of each drive
//    active), so there are at most M full steps and (d + 1) M steps in all.
//  Choice rules (only for determinism; the proof needs none): p is the most violated
//  constraint, ties to the lowest index; the dropped constraint is the least ratio u_j / r_j,
//  ties to the earliest added. In floating point, a constraint counts as violated beyond a
//  scale-relative tolerance, and z as zero below a relative one (degenerate and dependent
//  normals). The proven bound M is large (5281 for nu = 8); the solver also stops at the hard
//  bound kNullSpaceQpMaxIterations (status kIterationLimit), far above what the tests see
//  (tests/control/test_null_space_qp.cpp records the largest count over its cases).

#include <cstdint>

#include "pkm/kinematics/types.hpp"

namespace pkm::ctl {

/// Orthonormal basis N of null(G), nu x d (the columns of nullSpaceBasis).
using NullBasis = kin::BoundedMatrix<kin::kMaxJoints, kin::kMaxJoints>;
/// Coefficients beta over N, size d.
using NullCoefficients = kin::BoundedVector<kin::kMaxJoints>;

/// Hard bound on the active-set steps of one solve (each step is O(nu d + d^3)).
inline constexpr int kNullSpaceQpMaxIterations = 100;

enum class QpStatus : std::uint8_t {
  kOptimal = 0,     ///< beta is the minimiser (within the scale-relative tolerance)
  kInfeasible,      ///< no beta satisfies the limits; beta is the last iterate
  kIterationLimit,  ///< kNullSpaceQpMaxIterations reached; beta is the last iterate
  kInvalidInput,    ///< sizes disagree or non-finite data; beta = 0
};

const char* toString(QpStatus s);

struct QpResult {
  QpStatus status = QpStatus::kOptimal;
  int iterations = 0;  ///< active-set steps taken (0: tau_0 was within the limits)
  int active = 0;      ///< size of the final active set
};

/// The null-space correction (problem 1 above): beta minimising ||beta|| with
/// |tau0_i + (N beta)_i| <= L_i; N is nu x d with orthonormal columns (d >= 1), limits > 0
/// (infinity allowed: that drive has no constraint). Real-time safe.
QpResult nullSpaceCorrection(const kin::ActuatorVector& tau0, const NullBasis& N,
                             const kin::ActuatorVector& limits, NullCoefficients& beta) noexcept;

/// The motion scaling (problem 2 above): the largest s in [0, 1] for which some beta gives
/// |s tau_m,i + p_i + (N beta)_i| <= L_i for every i, with p any preload in null(G) and N a
/// basis of null(G) = range(G^T)^perp. Needs only G^T (nu x 2, full column rank for the
/// answer to be exact). Real-time safe.
double motionScale(const kin::ActuationJacobianT& GT, const kin::ActuatorVector& tau_m,
                   const kin::ActuatorVector& limits) noexcept;

}  // namespace pkm::ctl
