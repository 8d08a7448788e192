// pkm dynamics: one evaluation of the constrained dynamics (paper eq. 7-13) at a state.

#include <cstdio>
#include <stdexcept>
#include <string>

#include "cli_common.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/dynamics/end_effector_motion.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"

namespace pkm::cli {

void declareDynamics(CLI::App& c) {
  cmdline::setProse(
      c,
      "One evaluation of the constrained dynamics of the cut-open chains at the end-effector\n"
      "state (X, Y) [m], (VX, VY) [m/s] on the config's working mode, with the actuator torques\n"
      "T1..Tnu [N m] (joint side, in the config's actuator order; friction off):\n"
      "  M Theta_dd + C + N = tau + A^T lambda (eq. 7), lambda of eq. (10), Theta_dd of\n"
      "  eq. (11)-(12), P_w = I - A^T (A M^-1 A^T)^-1 A M^-1 and the end-effector acceleration.\n"
      "Theta = (theta_1..theta_N, phi_1..phi_N), Theta_d = J X_d.\n");
  declareConfig(c);
  cmdline::value(c, "x", "X", "end-effector x [m]")->required();
  cmdline::value(c, "y", "Y", "end-effector y [m]")->required();
  cmdline::value(c, "vx", "VX", "end-effector velocity x [m/s]")->required();
  cmdline::value(c, "vy", "VY", "end-effector velocity y [m/s]")->required();
  cmdline::value(c, "torque", "T1,..,Tnu", "actuator torques [N m], one per actuated joint")
      ->required();
  declareJson(c, "machine-readable output: xdd, theta_dd, lambda, M, P_w (and theta, theta_d)");
}

int runDynamics(const Args& args) {
  const model::Mechanism m = loadConfig(args);
  const Eigen::Vector2d X(args.number("x"), args.number("y"));
  const Eigen::Vector2d X_d(args.number("vx"), args.number("vy"));
  const std::vector<double> torque = args.numbers("torque");

  dyn::InertialModel im;
  try {
    im = dyn::InertialModel::fromMechanism(m);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("inertial model: ") + e.what());
  }
  const kin::Geometry& g = im.geometry;
  if (static_cast<int>(torque.size()) != g.num_actuated) {
    throw UsageError("--torque: expected " + std::to_string(g.num_actuated) +
                     " values (one per actuated joint), got " + std::to_string(torque.size()));
  }
  kin::JointVector q;
  if (kin::inverseKinematics(g, X, g.branch, q) != kin::Status::kOk) {
    throw std::runtime_error("point (" + std::to_string(X.x()) + ", " + std::to_string(X.y()) +
                             ") is not reachable by every chain on branch " +
                             kin::formatBranch(g.branch));
  }
  kin::VelocityMap J;
  if (kin::velocityMap(g, q, J) != kin::Status::kOk) {
    throw std::runtime_error("a chain is stretched or folded at this point (J is singular)");
  }
  const kin::JointVector qd = J * X_d;
  dyn::DynamicsState s;
  if (dyn::evaluate(im, q, qd, s) != kin::Status::kOk) {
    throw std::runtime_error("the constraints are dependent here (A M^-1 A^T is singular)");
  }
  kin::ActuatorVector tau_a(g.num_actuated);
  for (int k = 0; k < g.num_actuated; ++k) tau_a(k) = torque[static_cast<std::size_t>(k)];
  kin::JointVector tau, qdd;
  dyn::ambientTorque(g, tau_a, tau);
  kin::ConstraintVector lambda;
  dyn::forwardDynamics(s, qd, tau, qdd, lambda);  // eq. (10)-(12)
  const Eigen::Vector2d X_dd = dyn::endEffectorAcceleration(g, 0, q, qd, qdd);

  if (args.has("json")) {
    nlohmann::json out;
    out["xdd"] = toJsonVector(X_dd);
    out["theta_dd"] = toJsonVector(qdd);
    out["lambda"] = toJsonVector(lambda);
    out["M"] = toJson(s.M);
    out["P_w"] = toJson(s.P_w);
    out["theta"] = toJsonVector(q);
    out["theta_d"] = toJsonVector(qd);
    printJson(out);
    return 0;
  }
  const int n = g.numJoints();
  std::printf("X = (%.6f, %.6f) m, X_d = (%.6f, %.6f) m/s, branch %s\n", X.x(), X.y(), X_d.x(),
              X_d.y(), kin::formatBranch(g.branch).c_str());
  std::printf("X_dd = (%.6f, %.6f) m/s^2\n", X_dd.x(), X_dd.y());
  std::printf("  %-8s %14s %14s %14s\n", "joint", "Theta [rad]", "Theta_d", "Theta_dd");
  for (int j = 0; j < n; ++j) {
    std::printf("  %-8s %14.6f %14.6f %14.6f\n", g.jointName(j).c_str(), q(j), qd(j), qdd(j));
  }
  std::printf("lambda [N]:");
  for (int k = 0; k < lambda.size(); ++k) std::printf(" %.6f", lambda(k));
  std::printf("\nkinetic energy %.6g J\n", dyn::kineticEnergy(s, qd));
  return 0;
}

}  // namespace pkm::cli
