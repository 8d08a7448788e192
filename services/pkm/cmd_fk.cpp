// pkm fk: forward kinematics from actuator angles: every solution with its working mode.

#include <cstdio>
#include <numbers>

#include "cli_common.hpp"
#include "pkm/kinematics/forward_kinematics.hpp"

namespace pkm::cli {

void declareFk(CLI::App& c) {
  cmdline::setProse(
      c,
      "Forward kinematics from the actuated joints' angles (radians, or degrees with --degrees),\n"
      "in the order of --actuated (default: the config's actuated joints).\n"
      "With two actuators: every exact solution (up to 4 for theta1, theta2 on the HKUST rig).\n"
      "With more: the least-squares solutions by G~ iteration whose encoder-consistency\n"
      "residual is at most --tolerance.\n");
  declareConfig(c);
  cmdline::value(c, "angles", "a,b[,c...]", "the actuated joints' angles")->required();
  declareActuated(c);
  cmdline::flag(c, "degrees", "--angles in degrees");
  cmdline::value(c, "tolerance", "RAD",
                 "largest encoder-consistency residual of a solution with more than two "
                 "actuators")
      ->default_str("1e-3");
  declareJson(c, "machine-readable output (angles in radians)");
}

int runFk(const Args& args) {
  const model::Mechanism m = loadConfig(args);
  const kin::Geometry g = geometryFrom(m, args);
  const std::vector<double> angles = args.numbers("angles");
  if (static_cast<int>(angles.size()) != g.num_actuated) {
    throw UsageError("--angles has " + std::to_string(angles.size()) + " values for " +
                     std::to_string(g.num_actuated) + " actuated joints");
  }
  const double scale = args.has("degrees") ? std::numbers::pi / 180.0 : 1.0;
  kin::ActuatorVector qa(g.num_actuated);
  for (int k = 0; k < g.num_actuated; ++k) qa(k) = angles[static_cast<std::size_t>(k)] * scale;
  const double tol = args.number("tolerance", 1e-3);
  if (!(tol > 0.0)) throw UsageError("--tolerance must be positive");

  const kin::FkAllResult all = kin::solveForward(g, qa, tol);
  if (all.self_motion) {
    throw std::runtime_error(
        "these actuator angles leave the mechanism a self-motion "
        "(an unstable singularity): no isolated solution");
  }
  const int n = g.num_chains;
  if (args.has("json")) {
    nlohmann::json sols = nlohmann::json::array();
    for (const auto& s : all.solutions) {
      sols.push_back({{"x", s.X.x()},
                      {"y", s.X.y()},
                      {"theta", toJsonVector(s.q.head(n))},
                      {"phi", toJsonVector(s.q.tail(n))},
                      {"branch", branchJson(s.branch)},
                      {"residual", s.residual}});
    }
    printJson({{"solutions", sols}});
    return 0;
  }
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::printf("%zu solution(s)\n", all.solutions.size());
  for (const auto& s : all.solutions) {
    std::printf("  X = (%.6f, %.6f) m  branch %s  residual %.3g rad\n", s.X.x(), s.X.y(),
                kin::formatBranch(s.branch).c_str(), s.residual);
    for (int i = 0; i < n; ++i) {
      std::printf("    theta%d = %10.4f deg  phi%d = %10.4f deg\n", i + 1, s.q(i) * kDeg, i + 1,
                  s.q(n + i) * kDeg);
    }
  }
  return 0;
}

}  // namespace pkm::cli
