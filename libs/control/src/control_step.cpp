#include "pkm/control/control_step.hpp"

#include <stdexcept>

namespace pkm::ctl {

namespace {

EstimatorConfig withPeriod(EstimatorConfig e, double period) {
  e.period = period;
  return e;
}

}  // namespace

ControllerKind parseControllerKind(const std::string& name) {
  if (name == "kinematic") return ControllerKind::kKinematic;
  if (name == "pd") return ControllerKind::kJointPd;
  if (name == "computed-torque") return ControllerKind::kComputedTorque;
  throw std::invalid_argument("unknown controller '" + name +
                              "' (expected kinematic, pd or computed-torque)");
}

const char* toString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kKinematic:
      return "kinematic";
    case ControllerKind::kJointPd:
      return "pd";
    case ControllerKind::kComputedTorque:
      return "computed-torque";
  }
  return "?";
}

model::Mechanism scaledMechanism(const model::Mechanism& m, const ModelScale& scale) {
  model::Mechanism s = m;
  for (model::Chain& c : s.chains) {
    for (model::Link* l : {&c.proximal, &c.distal}) {
      l->mass *= scale.mass;
      l->inertia *= scale.inertia;
    }
  }
  s.end_effector.mass *= scale.mass;
  for (model::Drive& d : s.drives) d.rotor_inertia *= scale.inertia;
  return s;
}

ControlStep::ControlStep(const model::Mechanism& m, ControllerKind kind,
                         const ControllerConfig& cfg)
    : kind_(kind),
      estimator_(kin::Geometry::fromMechanism(m), withPeriod(cfg.estimator, cfg.period)),
      kinematic_(cfg.kinematic),
      pd_(kin::Geometry::fromMechanism(m), cfg.pd),
      computed_torque_(scaledMechanism(m, cfg.model_scale), cfg.computed_torque),
      distributor_(TorqueDistributor::driveLimits(m), cfg.preload) {
  tau_motion_.setZero(static_cast<Eigen::Index>(m.actuated.size()));
}

Status ControlStep::reset(const kin::ActuatorVector& qa, const Eigen::Vector2d& X_guess) noexcept {
  return estimator_.reset(qa, X_guess);
}

Status ControlStep::step(const kin::ActuatorVector& qa, const TrajectorySample& ref,
                         kin::ActuatorVector& tau_a) noexcept {
  tau_a.setZero(tau_motion_.size());
  if (const Status s = estimator_.update(qa); s != Status::kOk) return s;
  return control(estimator_.state(), ref, tau_a);
}

Status ControlStep::control(const EndEffectorState& est, const TrajectorySample& ref,
                            kin::ActuatorVector& tau_a) noexcept {
  tau_a.setZero(tau_motion_.size());
  Status s = Status::kOk;
  switch (kind_) {
    case ControllerKind::kKinematic:
      s = kinematic_.compute(est, ref, tau_motion_);
      break;
    case ControllerKind::kJointPd:
      s = pd_.compute(est, ref, tau_motion_);
      break;
    case ControllerKind::kComputedTorque:
      s = computed_torque_.compute(est, ref, tau_motion_);
      break;
  }
  if (s != Status::kOk) {
    tau_a.setZero(tau_motion_.size());
    return s;
  }
  distribution_ = distributor_.distribute(est.GT, est.G_tilde, tau_motion_, tau_a);
  return distribution_.status;
}

}  // namespace pkm::ctl
