#pragma once
// The state estimator's logic as a pure core: no DDS, no threads, no logging. Forward
// kinematics via G~ from the last estimate (paper §4.1, ctl::StateEstimator), velocities,
// passive angles, the encoder-consistency residual and sigma_min of the actuation Jacobian
// G^T (eq. 1). A joint sample is used only if it is for this mechanism's drives, finite and
// newer than the last one used. The first usable sample starts the estimator from the full
// FK solution on the configured branch (it allocates, once); every later one is a real-time
// update that does not allocate.

#include <cstdint>
#include <span>

#include "pkm/control/state_estimator.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/types.hpp"

namespace pkm::svc {

/// The gateway's joint_state as the estimator uses it.
struct JointSample {
  std::uint64_t cycle = 0;
  std::span<const int> joints;        ///< ambient index of each drive
  std::span<const double> positions;  ///< rad, at the joint
};

enum class EstimatorStatus : std::uint8_t {
  kOk = 0,           ///< a valid estimate
  kRejected,         ///< not for these drives, non-finite, repeated or old: nothing published
  kColdStartFailed,  ///< no FK solution on the configured branch: an invalid estimate
  kUpdateFailed,     ///< the FK update failed; the previous estimate is kept (invalid)
};

/// What the estimator publishes for one accepted sample.
struct Estimate {
  bool valid = false;
  const ctl::EndEffectorState* state = nullptr;  ///< X, X_dot, q, qd, residual, G^T
  double sigma_min = 0.0;                        ///< of G^T (0 when invalid)
  double condition = 0.0;                        ///< of G^T (0 when invalid)
};

class EstimatorCore {
 public:
  /// Configure-time; throws std::invalid_argument on bad settings.
  EstimatorCore(const kin::Geometry& g, const ctl::EstimatorConfig& cfg);

  EstimatorStatus update(const JointSample& js) noexcept;
  /// The estimate of the last update that was not kRejected.
  const Estimate& estimate() const { return out_; }
  const kin::Geometry& geometry() const { return geometry_; }
  std::uint64_t lastCycle() const { return last_cycle_; }
  std::uint64_t rejectedInputs() const { return rejected_; }
  bool started() const { return started_; }

 private:
  bool accept(const JointSample& js) noexcept;
  bool coldStart() noexcept;

  kin::Geometry geometry_;
  ctl::StateEstimator estimator_;
  kin::ActuatorVector qa_;
  Estimate out_;
  bool started_ = false, has_last_ = false;
  std::uint64_t last_cycle_ = 0, rejected_ = 0;
};

}  // namespace pkm::svc
