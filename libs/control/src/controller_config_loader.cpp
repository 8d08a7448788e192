#include "pkm/control/controller_config_loader.hpp"

#include <string>

#include "pkm/model/config_loader.hpp"
#include "pkm/model/yaml_field.hpp"

namespace pkm::ctl {

namespace {

using model::Field;

// Sets `out` from the key when it is present.
void optionalPositive(const Field& parent, const char* key, double& out) {
  if (const Field f = parent.child(key); f.defined()) out = f.positive();
}
void optionalNonNegative(const Field& parent, const char* key, double& out) {
  if (const Field f = parent.child(key); f.defined()) out = f.nonNegative();
}

ControllerConfig build(const YAML::Node& root, const std::string& file, const model::Mechanism& m) {
  ControllerConfig cfg;
  const Field top = Field::root(&file, root);
  if (!root.IsMap()) top.fail("expected a mapping at the top level");
  const Field c = top.child("controller");
  if (!c.defined()) return cfg;
  c.rejectUnknownKeys({"period", "kinematic", "pd", "computed_torque", "estimator", "preload",
                       "trajectory_check", "model_scale"});
  if (const Field f = c.child("period"); f.defined()) {
    cfg.period = f.positive();
    if (cfg.period > 0.1) f.fail("a control period above 0.1 s is not supported");
  }
  if (const Field k = c.child("kinematic"); k.defined()) {
    k.rejectUnknownKeys({"k", "kd"});
    optionalPositive(k, "k", cfg.kinematic.k);
    optionalNonNegative(k, "kd", cfg.kinematic.kd);
  }
  if (const Field p = c.child("pd"); p.defined()) {
    p.rejectUnknownKeys({"kp", "kd"});
    optionalPositive(p, "kp", cfg.pd.kp);
    optionalNonNegative(p, "kd", cfg.pd.kd);
  }
  if (const Field t = c.child("computed_torque"); t.defined()) {
    t.rejectUnknownKeys({"kp", "kd", "friction_feedforward"});
    optionalPositive(t, "kp", cfg.computed_torque.kp);
    optionalPositive(t, "kd", cfg.computed_torque.kd);
    if (const Field f = t.child("friction_feedforward"); f.defined()) {
      cfg.computed_torque.friction_feedforward = f.boolean();
    }
  }
  if (const Field e = c.child("estimator"); e.defined()) {
    e.rejectUnknownKeys(
        {"cartesian_bandwidth", "joint_bandwidth", "fk_max_iterations", "fk_step_tol"});
    optionalPositive(e, "cartesian_bandwidth", cfg.estimator.cartesian_bandwidth);
    optionalPositive(e, "joint_bandwidth", cfg.estimator.joint_bandwidth);
    if (const Field f = e.child("fk_max_iterations"); f.defined()) {
      cfg.estimator.fk.max_iterations = f.integer();
      if (cfg.estimator.fk.max_iterations < 1) f.fail("must be at least 1");
    }
    optionalPositive(e, "fk_step_tol", cfg.estimator.fk.step_tol);
  }
  // The observers' discrete poles exp(-bandwidth * period) need bandwidth * period <= 5.
  for (const char* key : {"cartesian_bandwidth", "joint_bandwidth"}) {
    const Field e = c.child("estimator");
    const Field f = e.defined() ? e.child(key) : e;
    const double bw = f.defined()                             ? f.number()
                      : std::string(key) == "joint_bandwidth" ? cfg.estimator.joint_bandwidth
                                                              : cfg.estimator.cartesian_bandwidth;
    if (bw * cfg.period > 5.0) {
      (f.defined() ? f : c.child("period")).fail("observer bandwidth times period exceeds 5");
    }
  }
  if (const Field p = c.child("preload"); p.defined()) {
    p.rejectUnknownKeys({"vector", "min_torque", "sign"});
    if (const Field v = p.child("vector"); v.defined()) {
      const std::size_t n = v.sequenceSize();
      if (n != m.actuated.size()) {
        v.fail("expected " + std::to_string(m.actuated.size()) +
               " entries (one per actuated joint), got " + std::to_string(n));
      }
      cfg.preload.v.resize(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        cfg.preload.v(static_cast<Eigen::Index>(i)) = v.element(i).number();
      }
    }
    optionalNonNegative(p, "min_torque", cfg.preload.min_torque);
    if (const Field s = p.child("sign"); s.defined()) {
      cfg.preload.sign = s.integer();
      if (cfg.preload.sign != 1 && cfg.preload.sign != -1) s.fail("must be +1 or -1");
    }
  }
  if (const Field t = c.child("trajectory_check"); t.defined()) {
    t.rejectUnknownKeys({"sample_period", "chain_margin", "min_singular_value"});
    optionalPositive(t, "sample_period", cfg.trajectory.sample_period);
    optionalNonNegative(t, "chain_margin", cfg.trajectory.chain_margin);
    optionalNonNegative(t, "min_singular_value", cfg.trajectory.min_singular_value);
    if (const Field f = t.child("chain_margin");
        f.defined() && cfg.trajectory.chain_margin >= 1.0) {
      f.fail("must be below 1 (it bounds |sin(phi_i - theta_i)|)");
    }
  }
  if (const Field s = c.child("model_scale"); s.defined()) {
    s.rejectUnknownKeys({"mass", "inertia"});
    optionalPositive(s, "mass", cfg.model_scale.mass);
    optionalPositive(s, "inertia", cfg.model_scale.inertia);
  }
  cfg.estimator.period = cfg.period;
  return cfg;
}

}  // namespace

ControllerConfig parseControllerConfig(const std::string& yaml_text, const std::string& name,
                                       const model::Mechanism& m) {
  return build(model::parseYaml(yaml_text, name), name, m);
}

ControllerConfig loadControllerConfig(const std::string& path, const model::Mechanism& m) {
  return parseControllerConfig(model::readConfigFile(path), path, m);
}

}  // namespace pkm::ctl
