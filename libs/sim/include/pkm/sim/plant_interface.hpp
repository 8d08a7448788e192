#pragma once
// What the gateway, `pkm simulate` and `pkm track` need of a plant, so that the project's own
// model (Plant: the paper's constrained dynamics) and a foreign physics engine (MujocoPlant)
// are interchangeable behind them. reset(), step() and the readers do not allocate or throw.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::sim {

struct PlantOptions;
struct PlantState;

enum class PlantKind : std::uint8_t {
  kModel,   ///< Plant: the project's model (RK4 on eq. 10-12, projection onto the manifold)
  kMujoco,  ///< MujocoPlant: MuJoCo 2.2's soft-constrained multibody dynamics
};

/// "model" / "mujoco"; throws std::invalid_argument naming the accepted values.
PlantKind parsePlantKind(const std::string& name);
const char* toString(PlantKind kind);

class PlantInterface {
 public:
  virtual ~PlantInterface() = default;

  /// Starts at X with velocity X_d on the configured branch (Theta = IK(X), Theta_d = J X_d).
  virtual kin::Status reset(const Eigen::Vector2d& X, const Eigen::Vector2d& X_d) = 0;
  /// Advances one period with tau_cmd (actuator order, joint-side N m) held.
  virtual kin::Status step(const kin::ActuatorVector& tau_cmd) = 0;
  virtual const PlantState& state() const = 0;
  /// Latched encoder angles of the actuated joints (sampled at the end of each period).
  virtual void readEncoders(kin::ActuatorVector& angles) const = 0;
  virtual const kin::Geometry& geometry() const = 0;
};

/// A configured plant of `kind`; throws std::invalid_argument on a bad mechanism or options.
std::unique_ptr<PlantInterface> makePlant(PlantKind kind, const model::Mechanism& mechanism,
                                          const PlantOptions& options);

}  // namespace pkm::sim
