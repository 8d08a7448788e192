#pragma once
// The plant simulated by MuJoCo (2.2, C API) instead of the project's own model: an independent
// formulation of the same mechanism, so that a modelling error shared by the controller and
// Plant shows up against it.
//
// The MJCF model is written from the mechanism (mujocoModelXml) and loaded from memory:
//  - each chain an open tree: the proximal link on a hinge at A_i (its angle is theta_i), the
//    distal link on a hinge at the elbow (its angle is the relative phi_i - theta_i); link mass
//    at the centre of mass along the link, inertia about it; the end-effector point mass folded
//    into the distal link of the chain that carries it; no geoms, no contacts;
//  - the loop closed by a `connect` equality per chain k > 1: tip of chain k = tip of chain 1,
//    soft (MuJoCo constraints are), with solref (timeconst, dampratio) of MujocoOptions;
//  - a motor per actuated joint (ctrlrange = the drive's torque limit), the drive's viscous
//    friction as joint damping, its Coulomb friction as frictionloss (MuJoCo's dry-friction
//    constraint with the same solref, not the smooth tanh of Plant), its reflected rotor
//    inertia J_r g^2 as armature;
//  - RK4 with MujocoOptions::timestep, period / timestep steps per control period, the command
//    held (zero-order hold).
// MuJoCo's equality constraints are soft: paths agree with the rigid model closely (see
// tests/sim/test_mujoco_plant.cpp for the tolerance), instantaneous accelerations do not.
//
// Supported: actuated base joints (theta_i) only; an actuated elbow has its torque between two
// links in the project's convention (on the absolute phi_i), which a MuJoCo hinge motor is not.
// configure() allocates and throws; reset(), step() and the readers do not allocate or throw.

#include <memory>
#include <string>
#include <vector>

#include "pkm/sim/drive_model.hpp"
#include "pkm/sim/encoder_model.hpp"
#include "pkm/sim/plant.hpp"
#include "pkm/sim/plant_interface.hpp"

struct mjModel_;
struct mjData_;

namespace pkm::sim {

/// The MJCF text of the mechanism (what MujocoPlant loads). Throws std::invalid_argument for a
/// mechanism it cannot express (an actuated elbow, a drive on an unactuated joint).
std::string mujocoModelXml(const model::Mechanism& m, const PlantOptions& options);

class MujocoPlant final : public PlantInterface {
 public:
  MujocoPlant();
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  /// Writes and compiles the MJCF model, allocates mjData. Throws std::invalid_argument with
  /// MuJoCo's message when it refuses the model. The plant then needs a reset().
  void configure(const model::Mechanism& mechanism, const PlantOptions& options = {});

  kin::Status reset(const Eigen::Vector2d& X, const Eigen::Vector2d& X_d) override;
  /// kSingular when MuJoCo refuses the step (its warning counters: a command beyond 1e10, a
  /// bad position, velocity or acceleration, a singular inertia), kInvalidInput on a wrongly
  /// sized or non-finite command; the state is then left at the start of the period.
  kin::Status step(const kin::ActuatorVector& tau_cmd) override;

  /// Theta and Theta_d from MuJoCo's joints (phi_i = theta_i + elbow angle), X and X_d from
  /// its site at chain 1's tip, kinetic and potential energy from MuJoCo (armature included),
  /// closure_error = max |tip_k - tip_1| of its sites, tau_friction = damping + frictionloss
  /// forces at the end of the period; friction_loss is integrated per MuJoCo step.
  const PlantState& state() const override { return state_; }
  void readEncoders(kin::ActuatorVector& angles) const override { angles = encoders_.angles(); }
  const kin::Geometry& geometry() const override { return geometry_; }
  const PlantOptions& options() const { return options_; }
  int stepsPerPeriod() const { return steps_; }

 private:
  void writeJoints(const kin::JointVector& q, const kin::JointVector& qd);
  void readState();

  kin::Geometry geometry_;
  DriveModel drives_;
  EncoderModel encoders_;
  PlantOptions options_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  int steps_ = 0;
  bool reset_done_ = false;
  std::vector<int> prox_qpos_, dist_qpos_;  ///< qpos / dof address of each chain's two hinges
  std::vector<int> tip_site_;               ///< site id of each chain's distal tip
  std::vector<double> jacp_;                ///< 3 x nv, translational Jacobian of chain 1's tip
  PlantState state_;
  kin::ActuatorVector qa_;
  double w_fric_ = 0.0;
};

}  // namespace pkm::sim
