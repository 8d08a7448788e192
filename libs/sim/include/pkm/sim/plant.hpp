#pragma once
// The simulated plant: forward dynamics of the closed chain (paper eq. 7, 10-12) with drives
// (torque clamp, friction, reflected rotor inertia in M) and encoders, advanced by one fixed
// control period per step() with the command held (zero-order hold).
//
// Two integrators, both classical RK4 with `substeps` fixed steps per period, both taking the
// accelerations from the paper's ambient formulation (dyn::forwardDynamics, eq. 10-12):
//  - kAmbientProjected (default): RK4 on (Theta, Theta_d); after every substep the state is
//    projected back onto the manifold: the position by Gauss-Newton on f(Theta) = 0
//    (minimum-norm corrections -A^T (A A^T)^-1 f until |f| <= closure_tol), the velocity by
//    Theta_d <- P_T Theta_d (eq. 13), the M-orthogonal projection onto ker A, i.e. the
//    correction of least kinetic energy. Projection instead of Baumgarte stabilisation: it
//    removes the drift to round-off each substep without gains to tune against the step size,
//    and the corrections are of the size of the RK4 truncation error. In ambient coordinates
//    the plant also passes through configurations where a chain is stretched or folded (its
//    working mode flips), which X cannot parameterise.
//  - kReduced: RK4 on (X, X_d), with Theta = IK(X) on the configured branch and
//    Theta_d = J X_d, X_dd the end-effector acceleration of the ambient Theta_dd. It has no drift
//    at all, but X stops parameterising the motion where a chain is stretched or folded (J blows
//    up and the true motion changes working mode), so it stops with kSingular once a chain comes
//    within |sin(phi_i - theta_i)| < reduced_margin of that. Used to cross-check the projected
//    integrator.
//
// configure() allocates and throws; reset(), step() and the readers do not allocate or throw.

#include <cstdint>

#include <Eigen/Core>

#include "pkm/dynamics/dynamics.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"
#include "pkm/sim/drive_model.hpp"
#include "pkm/sim/encoder_model.hpp"
#include "pkm/sim/plant_interface.hpp"

namespace pkm::sim {

enum class Integrator : std::uint8_t { kAmbientProjected, kReduced };

/// MujocoPlant only (pkm/sim/mujoco_plant.hpp). MuJoCo's constraints are soft and it drops
/// the J_dot v term of their acceleration, so the loop stays open by about
/// |J_dot v| * timeconst^2 and the path differs from the rigid one by as much: the default is
/// the stiffest time constant MuJoCo accepts at this step (two steps; tests/sim measures it).
struct MujocoOptions {
  double timestep = 1e-4;          ///< s, MuJoCo's RK4 step; period / timestep steps a period
  double solref_timeconst = 2e-4;  ///< s, loop closures and dry friction, >= 2 timestep
  double solref_dampratio = 1.0;   ///< their damping ratio
};

struct PlantOptions {
  double period = 1e-3;  ///< s, control period (the command is held over it)
  int substeps = 4;      ///< RK4 steps per period
  Integrator integrator = Integrator::kAmbientProjected;
  bool torque_limits = true;       ///< clamp commands to the drives' torque limits
  bool friction = true;            ///< viscous + Coulomb friction of the drives
  double coulomb_velocity = 1e-3;  ///< rad/s, v_s of the smooth Coulomb model tanh(v / v_s)
  EncoderOptions encoders;         ///< quantisation, noise, seed
  double closure_tol = 1e-13;      ///< m, position projection target (kAmbientProjected)
  int projection_iterations = 10;  ///< Gauss-Newton iterations at most per projection
  double reduced_margin = 0.05;    ///< kReduced: smallest |sin(phi_i - theta_i)| accepted
  MujocoOptions mujoco;            ///< MujocoPlant only
};

/// The plant's state after the last reset() or step().
struct PlantState {
  double t = 0.0;                                 ///< s since reset
  std::int64_t cycle = 0;                         ///< steps since reset
  Eigen::Vector2d X = Eigen::Vector2d::Zero();    ///< end-effector point (chain 1's tip), m
  Eigen::Vector2d X_d = Eigen::Vector2d::Zero();  ///< m/s
  kin::JointVector q;                             ///< Theta (continuous, not wrapped)
  kin::JointVector qd;                            ///< Theta_d
  kin::Branch branch;                             ///< working mode of each chain at q
  kin::ActuatorVector tau_applied;   ///< the command after clamping, held over the last period
  kin::ActuatorVector tau_friction;  ///< friction torques at the end of the last period
  bool saturated = false;            ///< the last command was clamped
  double kinetic_energy = 0.0;       ///< 1/2 Theta_d^T M Theta_d (with rotor inertia), J
  double potential_energy = 0.0;     ///< J (gravity)
  double actuator_work = 0.0;        ///< integral of tau_applied . theta_a_d since reset, J
  double friction_loss = 0.0;        ///< integral of -tau_friction . theta_a_d since reset, J
  double closure_error = 0.0;        ///< max |f(Theta)|, m
};

class Plant final : public PlantInterface {
 public:
  /// Builds the inertial model, drives and encoders. Throws std::invalid_argument on a bad
  /// mechanism or options. The plant then needs a reset().
  void configure(const model::Mechanism& mechanism, const PlantOptions& options = {});

  /// Starts at X with velocity X_d on the configured branch (Theta = IK(X), Theta_d = J X_d).
  /// kUnreachable / kSingular when X is not a regular point of the branch.
  kin::Status reset(const Eigen::Vector2d& X, const Eigen::Vector2d& X_d) override;
  /// Starts at an ambient state, projected onto the manifold first (kAmbientProjected only;
  /// kReduced re-derives Theta from X = chain 1's tip on the configured branch).
  kin::Status resetAmbient(const kin::JointVector& q, const kin::JointVector& qd);

  /// Advances one period with tau_cmd (actuator order, joint-side N m) held. On any status
  /// other than kOk the state is left at the start of the period.
  kin::Status step(const kin::ActuatorVector& tau_cmd) override;

  const PlantState& state() const override { return state_; }
  /// Latched encoder angles of the actuated joints (sampled at the end of each period).
  void readEncoders(kin::ActuatorVector& angles) const override { angles = encoders_.angles(); }
  const EncoderModel& encoders() const { return encoders_; }

  const kin::Geometry& geometry() const override { return model_.geometry; }
  const dyn::InertialModel& inertialModel() const { return model_; }
  const DriveModel& drives() const { return drives_; }
  const PlantOptions& options() const { return options_; }
  bool ready() const { return ready_; }

 private:
  /// Time derivative of the integrated state at (q, qd) with the held torque.
  struct Rate {
    kin::JointVector qdd;
    Eigen::Vector2d X_dd;
    double p_act, p_fric;  ///< actuator power, friction loss power (>= 0)
  };
  kin::Status rate(const kin::JointVector& q, const kin::JointVector& qd, Rate& r);
  kin::Status substepAmbient(double h);
  kin::Status substepReduced(double h);
  kin::Status configurationAt(const Eigen::Vector2d& X, const Eigen::Vector2d& X_d,
                              const kin::JointVector& q_ref, kin::JointVector& q,
                              kin::JointVector& qd);
  kin::Status projectPosition(kin::JointVector& q);
  kin::Status finishState();
  kin::Status start(const kin::JointVector& q, const kin::JointVector& qd, const Eigen::Vector2d& X,
                    const Eigen::Vector2d& X_d);

  dyn::InertialModel model_;
  DriveModel drives_;
  EncoderModel encoders_;
  PlantOptions options_;
  bool ready_ = false;
  bool reset_done_ = false;

  PlantState state_;
  kin::JointVector tau_amb_;  ///< the held actuator torque in ambient coordinates
  dyn::DynamicsState dyn_;    ///< workspace of rate()
  kin::Branch branch_;        ///< working mode the reduced integrator follows
  Eigen::Vector2d X_ = Eigen::Vector2d::Zero();  ///< integrated reduced state (kReduced)
  Eigen::Vector2d X_d_ = Eigen::Vector2d::Zero();
  double w_act_ = 0.0, w_fric_ = 0.0;
};

}  // namespace pkm::sim
