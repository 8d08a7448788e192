#pragma once
// The dynamic controller's logic as a pure core: no DDS, no threads, no logging. It obeys
// the supervisor: it runs only the trajectory the supervisor accepted; HOLD decelerates to
// and holds the current point; ESTOP, FAULT and INIT (and a supervisor lost or never heard)
// command zero torque. Its cycle is ctl::ControlStep::control (kinematic §4.1, joint PD
// Fig. 9 or computed torque eq. 15-16, then the distribution with preload in null(G), eq. 4)
// on the estimator's end-effector state completed by ctl::exactState. In DEGRADED mode it
// distributes over the remaining drives: a ControlStep for the full set and for every set the
// supervisor may leave (any drives lost, at least two left; for more than five drives, one or
// two lost) is built at configure time, so that switching allocates nothing. With two left
// (exact actuation, paper Example 2) there is no null space: no preload, and near the pair's
// singular curve (det G^T -> 0) the torque for a given force grows without bound until the
// drive limits saturate it; the supervisor holds before (sigma_min(G^T) < sigma_hold) and
// rejects a trajectory that crosses the curve.
//
// accept(), onSupervisor() and cycle() are the real-time path: they do not allocate and do not
// throw, except when a newly accepted trajectory's plan is built in cycle() (an event).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "pkm/control/control_step.hpp"
#include "pkm/control/controller_config.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"
#include "stack_mode.hpp"
#include "trajectory_request.hpp"

namespace pkm::svc {

/// The estimator's sample (ee_state) as the controller uses it.
struct ControllerEstimate {
  bool valid = false;
  Eigen::Vector2d X = Eigen::Vector2d::Zero();      ///< m
  Eigen::Vector2d X_dot = Eigen::Vector2d::Zero();  ///< m/s
  std::uint64_t cycle = 0;                          ///< of the joint_state it derives from
  long long time_ns = 0;                            ///< stamp of that joint_state
};

/// The supervisor's state as the controller uses it.
struct SupervisorSample {
  Mode mode = Mode::kInit;  ///< may hold a value out of range (refused)
  std::uint32_t accepted_trajectory = 0;
  std::span<const int> active_joints;  ///< the actuation in force (empty: unchanged)
};

enum class SupervisorUpdate : std::uint8_t {
  kOk = 0,
  kRejected,          ///< mode out of range: ignored (counted by the node)
  kActuationChanged,  ///< the active drives changed (degraded mode)
};

/// What one cycle did, for the node's log and status.
struct ControllerCycle {
  ctl::Status status = ctl::Status::kOk;  ///< of the control step (kOk when holding zero)
  bool zero_torque = false;               ///< mode or supervisor commanded zero torque
  bool no_torque = false;                 ///< the controller produced no torque (status says why)
  bool malformed_plan = false;            ///< the accepted trajectory's plan could not be built
  bool publish_status = false;            ///< every tenth cycle: time for controller_status
};

class ControllerCore {
 public:
  /// Configure-time: may throw on inconsistent settings.
  ControllerCore(const model::Mechanism& m, ctl::ControllerKind kind,
                 const ctl::ControllerConfig& cfg);
  ~ControllerCore();

  /// An estimate is used only when valid, finite and newer than the last one used; false:
  /// no command for it (the gateway's watchdog takes over), counted in rejectedInputs().
  bool accept(const ControllerEstimate& e) noexcept;
  /// Without a live supervisor nothing moves: a supervisor heard before and silent now is
  /// taken as ESTOP.
  void supervisorAlive(bool alive) noexcept;
  SupervisorUpdate onSupervisor(const SupervisorSample& s) noexcept;
  /// A trajectory request (an event; kept until the supervisor accepts it, 16 at most).
  void onTrajectory(const TrajectoryRequest& request);
  /// One cycle on an accepted estimate: tau, the torque of every drive of the mechanism in
  /// the order of m.actuated (a lost drive gets zero).
  ControllerCycle cycle(const ControllerEstimate& e, kin::ActuatorVector& tau) noexcept;

  ctl::ControllerKind kind() const { return kind_; }
  Mode mode() const { return mode_; }
  /// The trajectory being run (0: holding).
  std::uint32_t trajectoryId() const { return plan_ ? running_id_ : 0; }
  std::uint32_t finishedId() const { return finished_id_; }
  /// The trajectory the supervisor accepted last (0: none).
  std::uint32_t acceptedId() const { return accepted_id_; }
  const std::vector<int>& activeJoints() const { return active_->joints; }
  Eigen::Vector2d lastError() const { return last_err_; }
  double rmsError() const;
  double maxError() const { return max_err_; }
  std::uint64_t cycles() const { return cycle_; }
  std::uint64_t saturatedCycles() const { return saturated_; }
  std::uint64_t rejectedInputs() const { return rejected_; }
  const Eigen::Vector2d& holdPoint() const { return hold_point_; }

 private:
  struct Actuation {
    std::vector<int> joints;
    std::unique_ptr<ctl::ControlStep> step;
  };
  void holdHere() noexcept;
  bool maybeStartPlan(long long stamp_ns) noexcept;

  model::Mechanism m_;
  ctl::ControllerKind kind_;
  std::vector<Actuation> actuations_;
  const Actuation* active_ = nullptr;
  int nu_ = 0;
  std::map<std::uint32_t, TrajectoryRequest> requests_;
  std::optional<TrajectoryPlan> plan_;
  ctl::EndEffectorState state_;
  kin::ActuatorVector tau_active_;
  Eigen::Vector2d X_now_ = Eigen::Vector2d::Zero(), hold_point_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_err_ = Eigen::Vector2d::Zero();
  Mode mode_ = Mode::kInit;
  bool have_supervisor_ = false, started_ = false, has_last_ = false;
  bool unsupported_ = false;  ///< the supervisor's active set was not built: no torque
  std::uint32_t accepted_id_ = 0, running_id_ = 0, finished_id_ = 0;
  long long plan_t0_ns_ = 0;
  double sum_sq_ = 0.0, max_err_ = 0.0;
  std::uint64_t err_count_ = 0, cycle_ = 0, saturated_ = 0, rejected_ = 0, last_cycle_ = 0;
};

}  // namespace pkm::svc
