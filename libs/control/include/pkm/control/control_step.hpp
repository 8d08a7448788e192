#pragma once
// One real-time control cycle, everything preallocated at configure time (Pinocchio's
// Model / Data split: the mechanism and gains are constant, the workspace is written in
// place):
//   encoders theta_a -> FK update (kin::refineForward from the last estimate) + observers
//   -> controller (kinematic §4.1 | joint PD Fig. 9 | computed torque eq. 15)
//   -> distribution (preload in null(G), eq. 4; drive limits) -> tau_a.
// step() (and control(), the cycle without the estimator) does not allocate and does not
// throw; it returns a Status. On a status for which
// producedTorque() is false the output torque is zero.

#include <Eigen/Core>

#include "pkm/control/computed_torque_controller.hpp"
#include "pkm/control/controller_config.hpp"
#include "pkm/control/joint_pd_controller.hpp"
#include "pkm/control/kinematic_controller.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/control/status.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/control/trajectory.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::ctl {

class ControlStep {
 public:
  /// Configure-time: may throw (std::invalid_argument) on inconsistent settings.
  ControlStep(const model::Mechanism& m, ControllerKind kind, const ControllerConfig& cfg);

  /// Initialises the estimator from the encoders with X_guess as the FK seed.
  Status reset(const kin::ActuatorVector& qa, const Eigen::Vector2d& X_guess) noexcept;
  /// One cycle. Real-time safe.
  Status step(const kin::ActuatorVector& qa, const TrajectorySample& ref,
              kin::ActuatorVector& tau_a) noexcept;
  /// The cycle after the estimate: controller and distribution on an estimate made elsewhere
  /// (the distributed stack's controller gets it from the estimator; exactState() completes
  /// it). step() is the estimator update followed by this. Real-time safe.
  Status control(const EndEffectorState& est, const TrajectorySample& ref,
                 kin::ActuatorVector& tau_a) noexcept;

  ControllerKind kind() const { return kind_; }
  const kin::Geometry& geometry() const { return estimator_.geometry(); }
  const EndEffectorState& estimate() const { return estimator_.state(); }
  /// The controller's torque before preload and limits.
  const kin::ActuatorVector& motionTorque() const { return tau_motion_; }
  const DistributionResult& distribution() const { return distribution_; }
  const ComputedTorqueController& computedTorque() const { return computed_torque_; }
  const TorqueDistributor& distributor() const { return distributor_; }

 private:
  ControllerKind kind_;
  StateEstimator estimator_;
  KinematicController kinematic_;
  JointPdController pd_;
  ComputedTorqueController computed_torque_;
  TorqueDistributor distributor_;
  kin::ActuatorVector tau_motion_;
  DistributionResult distribution_;
};

}  // namespace pkm::ctl
