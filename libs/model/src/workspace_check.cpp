#include "pkm/model/workspace_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

namespace pkm::model {

namespace {

constexpr double kTol = 1e-9;  // m

struct Circle {
  Eigen::Vector2d c;
  double r;
};

double outer(const Chain& ch) {
  return ch.proximal.length + ch.distal.length;
}
double inner(const Chain& ch) {
  return std::fabs(ch.proximal.length - ch.distal.length);
}

bool inAll(const Mechanism& m, const Eigen::Vector2d& X) {
  for (const Chain& ch : m.chains) {
    const double r = (X - ch.base).norm();
    if (r > outer(ch) + kTol || r < inner(ch) - kTol) return false;
  }
  return true;
}

std::string chainPairReason(const Mechanism& m, std::size_t i, std::size_t j) {
  const Chain& a = m.chains[i];
  const Chain& b = m.chains[j];
  const double d = (a.base - b.base).norm();
  char buf[256];
  if (d > outer(a) + outer(b)) {
    std::snprintf(buf, sizeof buf,
                  "the chains cannot close anywhere: chains %zu and %zu cannot meet, their bases "
                  "are %.4g m apart and their reaches (l2 + l1) only %.4g + %.4g m",
                  i + 1, j + 1, d, outer(a), outer(b));
  } else {
    const bool a_hole = inner(a) - outer(b) > d;
    const std::size_t h = a_hole ? i : j;
    const std::size_t o = a_hole ? j : i;
    std::snprintf(buf, sizeof buf,
                  "the chains cannot close anywhere: chain %zu (reach %.4g m) stays inside chain "
                  "%zu's unreachable inner circle (|l2 - l1| = %.4g m, bases %.4g m apart)",
                  o + 1, outer(m.chains[o]), h + 1, inner(m.chains[h]), d);
  }
  return buf;
}

bool closes(const Mechanism& m) {
  std::vector<Circle> circles;
  for (const Chain& ch : m.chains) {
    circles.push_back({ch.base, outer(ch)});
    circles.push_back({ch.base, inner(ch)});
  }
  for (const Circle& c : circles) {
    if (inAll(m, c.c + Eigen::Vector2d(c.r, 0.0))) return true;
  }
  for (std::size_t a = 0; a < circles.size(); ++a) {
    for (std::size_t b = a + 1; b < circles.size(); ++b) {
      const Eigen::Vector2d d = circles[b].c - circles[a].c;
      const double dist = d.norm();
      const double r = circles[a].r;
      const double s = circles[b].r;
      if (dist < 1e-15 || dist > r + s + kTol || dist < std::fabs(r - s) - kTol) continue;
      const double along = (dist * dist + r * r - s * s) / (2.0 * dist);
      const double h = std::sqrt(std::max(0.0, r * r - along * along));
      const Eigen::Vector2d u = d / dist;
      const Eigen::Vector2d n(-u.y(), u.x());
      for (double sgn : {1.0, -1.0}) {
        if (inAll(m, circles[a].c + along * u + sgn * h * n)) return true;
      }
    }
  }
  return false;
}

// The closed-form inverse kinematics of chain i at X in its configured working mode: false
// when X is out of its reach or the chain is within kChainMargin of stretched / folded.
bool chainAngles(const Chain& ch, const Eigen::Vector2d& X, double& theta, double& phi) {
  const Eigen::Vector2d d = X - ch.base;
  const double l2 = ch.proximal.length;
  const double l1 = ch.distal.length;
  const double c = (d.squaredNorm() - l2 * l2 - l1 * l1) / (2.0 * l1 * l2);  // cos(phi - theta)
  if (!(c > -1.0 && c < 1.0)) return false;
  const double s = ch.branch * std::sqrt(1.0 - c * c);  // sin(phi - theta), sign = branch
  if (std::fabs(s) <= kChainMargin) return false;
  theta = std::atan2(d.y(), d.x()) - std::atan2(l1 * s, l2 + l1 * c);
  phi = theta + std::atan2(s, c);
  return true;
}

// sigma_min / sigma_max of the actuation normals N at X; negative when X is not usable.
double normalRatio(const Mechanism& m, const Eigen::Vector2d& X) {
  const int n = m.numChains();
  double theta[kMaxChains] = {};
  double phi[kMaxChains] = {};
  for (int i = 0; i < n; ++i) {
    if (!chainAngles(m.chains[static_cast<std::size_t>(i)], X, theta[i], phi[i])) return -1.0;
  }
  // Rows of N (= +-G^T row-normalised: theta_i's row of G^T is e(phi_i)^T / (l2_i sin(phi_i -
  // theta_i)), phi_i's e(theta_i)^T / (l1_i sin(theta_i - phi_i))).
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();  // N^T N
  for (int joint : m.actuated) {
    const int chain = joint % n;
    const double a = joint < n ? phi[chain] : theta[chain];
    const Eigen::Vector2d row(std::cos(a), std::sin(a));
    M += row * row.transpose();
  }
  const double tr = M.trace();
  const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc;
  const double lmin = std::max(0.0, det / lmax);  // accurate for the small one
  return lmax > 0.0 ? std::sqrt(lmin / lmax) : 0.0;
}

// Scans R's bounding box on an n x n grid.
void scan(const Mechanism& m, int nodes, WorkspaceCheck& out, double& spacing) {
  Eigen::Vector2d lo(-1e300, -1e300);
  Eigen::Vector2d hi(1e300, 1e300);
  for (const Chain& ch : m.chains) {
    const double R = outer(ch);
    lo = lo.cwiseMax(ch.base - Eigen::Vector2d(R, R));
    hi = hi.cwiseMin(ch.base + Eigen::Vector2d(R, R));
  }
  spacing = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / (nodes - 1);
  out.usable_points = 0;
  out.best_normal_ratio = 0.0;
  for (int j = 0; j < nodes; ++j) {
    for (int i = 0; i < nodes; ++i) {
      const Eigen::Vector2d X(lo.x() + (hi.x() - lo.x()) * i / (nodes - 1),
                              lo.y() + (hi.y() - lo.y()) * j / (nodes - 1));
      const double r = normalRatio(m, X);
      if (r < 0.0) continue;
      ++out.usable_points;
      out.best_normal_ratio = std::max(out.best_normal_ratio, r);
    }
  }
}

}  // namespace

WorkspaceCheck checkWorkspace(const Mechanism& m) {
  WorkspaceCheck out;
  for (std::size_t i = 0; i < m.chains.size(); ++i) {
    for (std::size_t j = i + 1; j < m.chains.size(); ++j) {
      const double d = (m.chains[i].base - m.chains[j].base).norm();
      const Chain& a = m.chains[i];
      const Chain& b = m.chains[j];
      if (d > outer(a) + outer(b) + kTol || inner(a) - outer(b) > d + kTol ||
          inner(b) - outer(a) > d + kTol) {
        out.problem = WorkspaceCheck::Problem::kCannotClose;
        out.reason = chainPairReason(m, i, j);
        return out;
      }
    }
  }
  if (!closes(m)) {
    out.problem = WorkspaceCheck::Problem::kCannotClose;
    out.reason =
        "the chains cannot close anywhere: every two of them can meet, but no point is within "
        "reach of all " +
        std::to_string(m.chains.size()) + " (|X - A_i| in [|l2_i - l1_i|, l2_i + l1_i])";
    return out;
  }
  double spacing = 0.0;
  int nodes = 161;
  scan(m, nodes, out, spacing);
  if (out.usable_points == 0 || out.best_normal_ratio <= kRankTolerance) {
    nodes = 1601;
    scan(m, nodes, out, spacing);
  }
  char buf[512];
  if (out.usable_points == 0) {
    out.problem = WorkspaceCheck::Problem::kOnlySingular;
    std::snprintf(buf, sizeof buf,
                  "the chains close only where one of them is stretched or folded (no point of "
                  "their common reach with every |sin(phi_i - theta_i)| > %g on a grid of "
                  "%.3g mm in the configured working modes)",
                  kChainMargin, spacing * 1e3);
    out.reason = buf;
  } else if (out.best_normal_ratio <= kRankTolerance) {
    std::string names;
    for (int j : m.actuated) names += (names.empty() ? "" : ",") + jointName(j, m.numChains());
    out.problem = WorkspaceCheck::Problem::kUncontrollable;
    std::snprintf(buf, sizeof buf,
                  "actuating %s leaves the mechanism uncontrollable everywhere: G^T (eq. 1) has "
                  "rank < 2 at every one of the %d usable nodes of a %d x %d grid over the "
                  "workspace in the configured working modes (sigma_min/sigma_max of its "
                  "row-normalised form at most %.2g)",
                  names.c_str(), out.usable_points, nodes, nodes, out.best_normal_ratio);
    out.reason = buf;
  }
  return out;
}

}  // namespace pkm::model
