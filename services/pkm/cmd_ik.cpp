// pkm ik: inverse kinematics at X, the actuation Jacobian G^T, G~ and the conditioning.

#include <cstdio>
#include <numbers>

#include "cli_common.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::cli {

void declareIk(CLI::App& c) {
  cmdline::setProse(
      c,
      "Inverse kinematics of every chain at the end-effector point (X, Y) [m] on a working\n"
      "mode (default: the config's), the actuation Jacobian G^T (delta theta_a = G^T delta X,\n"
      "paper eq. 1), G~ = (G G^T)^-1 G (delta X = G~ delta theta_a) and the smallest singular\n"
      "value and condition number of G^T.\n");
  declareConfig(c);
  cmdline::value(c, "x", "X", "end-effector x [m]")->required();
  cmdline::value(c, "y", "Y", "end-effector y [m]")->required();
  declareBranch(c);
  declareActuated(c);
  declareJson(c, "machine-readable output (angles in radians)");
}

int runIk(const Args& args) {
  const model::Mechanism m = loadConfig(args);
  const kin::Geometry g = geometryFrom(m, args);
  const Eigen::Vector2d X(args.number("x"), args.number("y"));

  kin::JointVector q;
  if (kin::inverseKinematics(g, X, g.branch, q) != kin::Status::kOk) {
    throw std::runtime_error("point (" + std::to_string(X.x()) + ", " + std::to_string(X.y()) +
                             ") is not reachable by every chain");
  }
  kin::VelocityMap J;
  const kin::Status js = kin::velocityMap(g, q, J);
  if (js != kin::Status::kOk) {
    throw std::runtime_error("a chain is stretched or folded at this point (J is singular)");
  }
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g, J, GT);
  kin::ForwardMap G_tilde;
  const bool regular = kin::forwardMap(GT, G_tilde) == kin::Status::kOk;
  const sing::SingularValues2 sv = sing::singularValues(GT);

  const int n = g.num_chains;
  if (args.has("json")) {
    nlohmann::json out;
    out["theta"] = toJsonVector(q.head(n));
    out["phi"] = toJsonVector(q.tail(n));
    out["branch"] = branchJson(g.branch);
    out["GT"] = toJson(GT);
    out["G_tilde"] = regular ? toJson(G_tilde) : nlohmann::json(nullptr);
    out["sigma_min"] = sv.min;
    out["cond"] = regular ? nlohmann::json(sv.condition()) : nlohmann::json(nullptr);
    printJson(out);
    return 0;
  }
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::printf("X = (%.6f, %.6f) m, branch %s\n", X.x(), X.y(), kin::formatBranch(g.branch).c_str());
  for (int i = 0; i < n; ++i) {
    std::printf("  chain %d: theta%d = %10.4f deg, phi%d = %10.4f deg\n", i + 1, i + 1, q(i) * kDeg,
                i + 1, q(n + i) * kDeg);
  }
  std::printf("G^T [rad/m]:\n");
  for (int k = 0; k < GT.rows(); ++k) {
    std::printf("  %-8s %12.6f %12.6f\n",
                g.jointName(g.actuated[static_cast<std::size_t>(k)]).c_str(), GT(k, 0), GT(k, 1));
  }
  if (regular) {
    std::printf("G~ [m/rad]:\n");
    for (int r = 0; r < 2; ++r) {
      std::printf(" ");
      for (int k = 0; k < G_tilde.cols(); ++k) std::printf(" %12.6f", G_tilde(r, k));
      std::printf("\n");
    }
  } else {
    std::printf("G~: undefined, G^T has lost rank\n");
  }
  std::printf("sigma_min(G^T) = %.6g rad/m, cond(G^T) = %.6g\n", sv.min, sv.condition());
  return 0;
}

}  // namespace pkm::cli
