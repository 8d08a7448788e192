#pragma once
// Is the described mechanism usable at all? Two checks the config loader runs on every
// mechanism (so every pkm command and every service refuses an unusable file at load time):
//
//  1. Closure: some point X is within reach of every chain, |X - A_i| in [|l2_i - l1_i|,
//     l2_i + l1_i] (the intersection R of the N annuli is not empty). Exact, not sampled: R is
//     compact, so if it is not empty its boundary is; a boundary point lies on one of the 2N
//     circles, and either that whole circle lies in R (then so does any one point of it) or
//     the boundary arc through the point ends where it meets another circle, at a pairwise
//     intersection point that lies in R. So R is empty iff none of the pairwise intersection
//     points of the circles and no test point per circle (its point at angle 0; a circle of
//     radius 0 is its centre) lies in every annulus (tolerance 1e-9 m).
//  2. Controllability: somewhere in R, away from every chain's stretched / folded
//     configuration (|sin(phi_i - theta_i)| > kChainMargin) in the configured working mode,
//     G^T (paper eq. 1) has rank 2. There rank G^T = rank N, N the actuation normals (theta_i
//     actuated: e(phi_i); phi_i actuated: e(theta_i); a chain with both actuated locks X), so
//     the check is sigma_min / sigma_max of N > kRankTolerance on a grid over R's bounding box
//     (161 x 161 nodes; 1601 x 1601 when the coarse grid finds no such node, for a thin R).
// The chains' inverse kinematics here is the closed form of one RR chain (independent of
// libs/kinematics, which depends on this library).

#include <string>

#include "pkm/model/mechanism.hpp"

namespace pkm::model {

inline constexpr double kChainMargin = 1e-3;    ///< |sin(phi_i - theta_i)| of a usable point
inline constexpr double kRankTolerance = 1e-6;  ///< sigma_min / sigma_max of N of rank 2

struct WorkspaceCheck {
  enum class Problem { kNone, kCannotClose, kOnlySingular, kUncontrollable };
  Problem problem = Problem::kNone;
  std::string reason;              ///< one sentence, empty when usable
  int usable_points = 0;           ///< grid nodes in R away from every chain's singularity
  double best_normal_ratio = 0.0;  ///< max sigma_min / sigma_max of N over those nodes
};

WorkspaceCheck checkWorkspace(const Mechanism& m);

}  // namespace pkm::model
