#pragma once
// Every setting of the control stack in one struct (the `controller:` section of the YAML
// configuration, controller_config_loader.hpp), with the defaults used when it is absent.
//
// Default gains (tuned on the simulated HKUST rig: 1 kHz, one cycle of latency, 20 000-count
// encoders; see docs/fig11). Both families are set to the same closed-loop bandwidth class,
// about 40 rad/s:
//  - computed torque: K_p = omega^2, K_d = 2 zeta omega with omega = 40 rad/s, zeta = 1
//    (kp = 1600 1/s^2, kd = 80 1/s);
//  - kinematic and joint PD: joint stiffness k = 100 N m/rad, damping 4 N m s/rad. Their
//    Cartesian natural frequencies sqrt(eig((J^T M J)^-1 G k G^T)) (stiffness_bandwidth.hpp)
//    range over 27..59 rad/s on the demo circle (bracketing 40 rad/s), with damping ratios
//    (k_d / 2) sqrt(eig / k) of about 0.5..1.2. `pkm track` prints them.

#include <string>

#include "pkm/control/computed_torque_controller.hpp"
#include "pkm/control/joint_pd_controller.hpp"
#include "pkm/control/kinematic_controller.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/control/trajectory_check.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::ctl {

enum class ControllerKind { kKinematic, kJointPd, kComputedTorque };

/// "kinematic" | "pd" | "computed-torque"; throws std::invalid_argument.
ControllerKind parseControllerKind(const std::string& name);
const char* toString(ControllerKind kind);

/// The controller's dynamic model (computed torque's M, C, rotor inertia) off the mechanism by
/// these factors, to study model error: every link and end-effector mass times `mass`, every
/// link inertia and reflected rotor inertia times `inertia`. The plant keeps the config's
/// values; the kinematic and PD laws use no dynamics.
struct ModelScale {
  double mass = 1.0;
  double inertia = 1.0;
};

/// The mechanism with its masses and inertias scaled (configuration time).
model::Mechanism scaledMechanism(const model::Mechanism& m, const ModelScale& scale);

struct ControllerConfig {
  double period = 1e-3;  ///< s, the control cycle
  KinematicGains kinematic;
  JointPdGains pd;
  ComputedTorqueGains computed_torque;
  EstimatorConfig estimator;  ///< its period is overwritten by `period`
  PreloadConfig preload;
  TrajectoryLimits trajectory;
  ModelScale model_scale;  ///< `model_scale: {mass, inertia}`, 1 = the mechanism's own
};

}  // namespace pkm::ctl
