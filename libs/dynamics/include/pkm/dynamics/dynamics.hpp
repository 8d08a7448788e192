#pragma once
// The extended Lagrangian model of the cut-open serial chains (paper §4.2a):
//   M Theta_dd + C(Theta, Theta_d) + N(Theta) = tau + A^T lambda        (eq. 7)
//   A Theta_d = 0,  A = df/dTheta = [df/dTheta_a, df/dTheta_p]          (eq. 8-9)
// with lambda from eq. (10), the closed form (11)-(12), the projections P_w, P_T (eq. 13),
// the reduced dynamics of Lemma 1 and the internal-force dynamics of eq. (14).
//
// Model / Workspace split (Pinocchio's Model / Data): InertialModel is constant after
// configure; DynamicsState is sized once and written by evaluate() without allocating.

#include <Eigen/Core>

#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::dyn {

using kin::BoundedMatrix;
using kin::BoundedVector;
using kin::kMaxConstraints;
using kin::kMaxJoints;

using JointMatrix = BoundedMatrix<kMaxJoints, kMaxJoints>;                 ///< n x n
using ConstraintMatrix = BoundedMatrix<kMaxConstraints, kMaxConstraints>;  ///< m x m
using JointVector = kin::JointVector;
using ConstraintVector = kin::ConstraintVector;

/// Constant inertial parameters, built from the mechanism at configure time.
struct InertialModel {
  kin::Geometry geometry;
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();
  struct Chain {
    double m2 = 0, c2 = 0, I2 = 0;  ///< proximal: mass, com distance, inertia about com
    double m1 = 0, c1 = 0, I1 = 0;  ///< distal
    double tip_mass = 0;            ///< end-effector point mass carried at this chain's tip
  };
  std::array<Chain, kin::kMaxChains> chains{};
  /// Reflected rotor inertia J_r g^2 of each ambient joint (zero for passive joints).
  std::array<double, kMaxJoints> rotor_inertia{};

  static InertialModel fromMechanism(const model::Mechanism& m);
};

/// Everything eq. (7)-(14) needs at one state, preallocated.
struct DynamicsState {
  JointMatrix M;  ///< combined inertia of the cut-open chains (SPD, block diagonal)
  JointMatrix M_inv;
  JointVector C;              ///< Coriolis / centrifugal vector C(Theta, Theta_d)
  JointVector N;              ///< gravity vector N(Theta)
  kin::ConstraintJacobian A;  ///< eq. (9)
  kin::ConstraintJacobian A_dot;
  ConstraintMatrix AMAt_inv;  ///< (A M^-1 A^T)^-1
  JointMatrix P_w;            ///< I - A^T (A M^-1 A^T)^-1 A M^-1            (eq. 11)
  JointMatrix P_T;            ///< I - M^-1 A^T (A M^-1 A^T)^-1 A            (eq. 13)
};

/// Fills M, M^-1, C, N, A, A_dot, (A M^-1 A^T)^-1, P_w, P_T at (q, qd).
/// kSingular when A M^-1 A^T is not invertible (A loses rank). Real-time safe.
kin::Status evaluate(const InertialModel& model, const JointVector& q, const JointVector& qd,
                     DynamicsState& s);

/// The generalized force the cut-open chains need for Theta_dd at (q, qd), with no
/// constraint force: w = M Theta_dd + C + N (eq. 7 with lambda = 0). M is block diagonal per
/// chain, so this costs O(N) where evaluate() is O(N^3) (its dense A M^-1 A^T). The same
/// per-chain terms as evaluate(). Real-time safe; false on a size mismatch or a non-finite
/// input.
bool openChainForce(const InertialModel& model, const JointVector& q, const JointVector& qd,
                    const JointVector& qdd, JointVector& w);

/// lambda = (A M^-1 A^T)^-1 [-A_dot Theta_d + A M^-1 (C + N - tau)]    (eq. 10)
void multiplier(const DynamicsState& s, const JointVector& qd, const JointVector& tau,
                ConstraintVector& lambda);

/// Theta_dd of eq. (11)-(12): M^-1 (tau + A^T lambda - C - N) with lambda of eq. (10).
void forwardDynamics(const DynamicsState& s, const JointVector& qd, const JointVector& tau,
                     JointVector& qdd, ConstraintVector& lambda);

/// Kinetic energy 1/2 Theta_d^T M Theta_d and potential energy (gravity) at q.
double kineticEnergy(const DynamicsState& s, const JointVector& qd);
double potentialEnergy(const InertialModel& model, const JointVector& q);

/// Ambient torque vector tau (n) from actuator torques tau_a in the geometry's actuator order
/// (tau = (tau_a, 0) up to ordering, paper §4.2a).
void ambientTorque(const kin::Geometry& g, const kin::ActuatorVector& tau_a, JointVector& tau);

}  // namespace pkm::dyn
