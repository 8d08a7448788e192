// The `controller:` section reader: defaults when absent, values when present, and errors
// that name file, line and key.

#include <gtest/gtest.h>

#include "pkm/control/controller_config_loader.hpp"
#include "pkm/model/config_loader.hpp"
#include "test_rig.hpp"

namespace pkm::ctl {
namespace {

const char* const kMechanism = R"(mechanism:
  name: two
  chains:
    - {base: [0, 0], proximal: {length: 0.3, mass: 0.5, com: 0.15, inertia: 0.004},
       distal: {length: 0.175, mass: 0.3, com: 0.08, inertia: 0.001}, branch: 1}
    - {base: [0.46, -0.155], proximal: {length: 0.3, mass: 0.5, com: 0.15, inertia: 0.004},
       distal: {length: 0.175, mass: 0.3, com: 0.08, inertia: 0.001}, branch: -1}
    - {base: [0.46, 0.155], proximal: {length: 0.3, mass: 0.5, com: 0.15, inertia: 0.004},
       distal: {length: 0.175, mass: 0.3, com: 0.08, inertia: 0.001}, branch: -1}
  end_effector: {mass: 0.2, chain: 1}
  actuated: [theta1, theta2, theta3]
)";

model::Mechanism mech() {
  return model::parseMechanism(kMechanism, "m.yaml");
}

// The error of parsing `text`, or "" when it parses.
std::string errorOf(const std::string& text) {
  try {
    parseControllerConfig(text, "c.yaml", mech());
  } catch (const model::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerConfigLoader, AbsentSectionGivesDefaults) {
  const ControllerConfig c = parseControllerConfig(kMechanism, "c.yaml", mech());
  const ControllerConfig d;
  EXPECT_EQ(c.period, d.period);
  EXPECT_EQ(c.kinematic.k, d.kinematic.k);
  EXPECT_EQ(c.computed_torque.kp, d.computed_torque.kp);
  EXPECT_EQ(c.preload.v.size(), 0);
}

TEST(ControllerConfigLoader, ReadsEveryKey) {
  const std::string text = std::string(kMechanism) + R"(controller:
  period: 0.002
  kinematic: {k: 11.0, kd: 0.3}
  pd: {kp: 12.0, kd: 0.4}
  computed_torque: {kp: 900.0, kd: 60.0, friction_feedforward: true}
  estimator: {cartesian_bandwidth: 100.0, joint_bandwidth: 120.0, fk_max_iterations: 7,
              fk_step_tol: 1.0e-8}
  preload: {vector: [0.1, -0.2, 0.3], min_torque: 0.25, sign: -1}
  trajectory_check: {sample_period: 0.01, chain_margin: 0.1, min_singular_value: 2.0}
  model_scale: {mass: 1.1, inertia: 0.9}
)";
  const ControllerConfig c = parseControllerConfig(text, "c.yaml", mech());
  EXPECT_EQ(c.model_scale.mass, 1.1);
  EXPECT_EQ(c.model_scale.inertia, 0.9);
  EXPECT_EQ(c.period, 0.002);
  EXPECT_EQ(c.estimator.period, 0.002);
  EXPECT_EQ(c.kinematic.k, 11.0);
  EXPECT_EQ(c.kinematic.kd, 0.3);
  EXPECT_EQ(c.pd.kp, 12.0);
  EXPECT_EQ(c.pd.kd, 0.4);
  EXPECT_EQ(c.computed_torque.kp, 900.0);
  EXPECT_EQ(c.computed_torque.kd, 60.0);
  EXPECT_TRUE(c.computed_torque.friction_feedforward);
  EXPECT_EQ(c.estimator.cartesian_bandwidth, 100.0);
  EXPECT_EQ(c.estimator.joint_bandwidth, 120.0);
  EXPECT_EQ(c.estimator.fk.max_iterations, 7);
  EXPECT_EQ(c.estimator.fk.step_tol, 1e-8);
  ASSERT_EQ(c.preload.v.size(), 3);
  EXPECT_EQ(c.preload.v(1), -0.2);
  EXPECT_EQ(c.preload.min_torque, 0.25);
  EXPECT_EQ(c.preload.sign, -1);
  EXPECT_EQ(c.trajectory.sample_period, 0.01);
  EXPECT_EQ(c.trajectory.chain_margin, 0.1);
  EXPECT_EQ(c.trajectory.min_singular_value, 2.0);
}

TEST(ControllerConfigLoader, ErrorsNameFileLineAndKey) {
  const std::string base(kMechanism);
  // Line numbers: the mechanism text has 11 lines; `controller:` is line 12.
  EXPECT_EQ(errorOf(base + "controller:\n  kinematic: {k: -1.0}\n"),
            "c.yaml:13: controller.kinematic.k: must be positive, got -1.0");
  EXPECT_EQ(errorOf(base + "controller:\n  gains: 3\n"),
            "c.yaml:13: controller.gains: unknown key");
  EXPECT_EQ(errorOf(base + "controller:\n  model_scale: {mass: 0}\n"),
            "c.yaml:13: controller.model_scale.mass: must be positive, got 0");
  EXPECT_EQ(errorOf(base + "controller:\n  model_scale: {length: 1.1}\n"),
            "c.yaml:13: controller.model_scale.length: unknown key");
  EXPECT_EQ(errorOf(base + "controller:\n  pd: {kp: fast}\n"),
            "c.yaml:13: controller.pd.kp: expected a number, got 'fast'");
  EXPECT_EQ(errorOf(base + "controller:\n  preload: {vector: [1, 2]}\n"),
            "c.yaml:13: controller.preload.vector: expected 3 entries (one per actuated joint), "
            "got 2");
  EXPECT_EQ(errorOf(base + "controller:\n  preload:\n    sign: 2\n"),
            "c.yaml:14: controller.preload.sign: must be +1 or -1");
  EXPECT_EQ(errorOf(base + "controller:\n  computed_torque: {friction_feedforward: maybe}\n"),
            "c.yaml:13: controller.computed_torque.friction_feedforward: expected true or "
            "false, got 'maybe'");
  EXPECT_EQ(errorOf(base + "controller:\n  period: 0.01\n  estimator: {joint_bandwidth: 600}\n"),
            "c.yaml:14: controller.estimator.joint_bandwidth: observer bandwidth times period "
            "exceeds 5");
}

TEST(ControllerConfigLoader, RigFileLoads) {
  const model::Mechanism m = test::rig();
  EXPECT_NO_THROW(loadControllerConfig(PKM_RIG_CONFIG, m));
  EXPECT_THROW(loadControllerConfig("/nonexistent.yaml", m), model::ConfigError);
}

}  // namespace
}  // namespace pkm::ctl
