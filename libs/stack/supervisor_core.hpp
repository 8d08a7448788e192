#pragma once
// The singularity supervisor's logic (DESIGN.md, "Safety chain") as a pure core: no DDS, no
// threads, no logging. The node (services/supervisor) reads the samples, converts them to the
// plain types below, calls the core and publishes what it holds; every mode change is queued
// as a Note that the node logs outside the core.
//
// Rules, in the order the core applies them to an estimate:
//  - INIT until every peer (gateway, estimator, controller) is alive, then READY (DEGRADED
//    with a drive lost);
//  - the encoder-consistency residual above residual_limit: ESTOP;
//  - a chain nearly stretched or folded (min |sin(phi_i - theta_i)| < chain_margin): HOLD;
//  - sigma_min(G^T) of the active actuation (paper eq. 1) below sigma_hold: HOLD;
//  - the accepted trajectory's end passed while RUNNING: READY (or DEGRADED).
// A peer that was alive and is lost: ESTOP naming every lost peer. Drive faults (reported by
// the gateway or marked by the operator) switch to the remaining drives (DEGRADED, paper
// Example 2); fewer than two left: ESTOP. Some drive faults stop the stack instead (FAULT),
// by the table below. Leaving HOLD, ESTOP or FAULT takes an operator reset with every peer alive.
//
// Drive fault table (driveFaultReaction): the reaction to a faulted drive by the fault_code
// drive_status reports for it, (source << 16) | code (drive_network.hpp: source 1 is the
// drive's own EMCY / 603Fh, with a CiA 301 / CiA 402 emergency error code). The faulted drive
// gets no torque in either case.
//   source 1 (drive), code        class                       supervisor
//   2310h, 2xxxh                  over-current, current       DEGRADED: the drive's own power
//                                                             stage; its joint goes passive,
//                                                             the others carry on (Example 2)
//   4310h, 4xxxh                  over-temperature            DEGRADED (the same)
//   8611h, 86xxh                  following error, position   FAULT: on a closed-loop mechanism
//                                 controller                  an axis that cannot follow means
//                                                             the mechanism is blocked or hit
//                                                             something; the other drives would
//                                                             push against it
//   7121h                         motor blocked               FAULT (the same)
//   73xxh                         sensor (encoder)            FAULT: the estimator needs every
//                                                             joint's encoder, passive or not
//   3xxxh                         voltage (DC link)           FAULT: the drives share the supply
//   anything else, and every gateway-side source (heartbeat, PDO, state machine, bus, start-up;
//   sources 2..6) or the sim gateway's codes (source 0)        DEGRADED
// The table sees the one code drive_status reports per drive: where a gateway-side fault
// outranks the drive's EMCY in the gateway's report (bus-off, start-up, reboot, heartbeat lost,
// no TPDO: drive_network.hpp), that fault's code is reported and the drive is DEGRADED.
// Fewer than two drives left is ESTOP whatever the class (it overrides FAULT). A FAULT names the
// joint, its code and class. The operator's reset acknowledges a FAULT-class code: it stays in
// the faulted set (DEGRADED while it lasts) and stops the stack again only if it clears and
// comes back, or another such code appears.
//
// onEstimate(), onDriveFaults() and watchPeers() are the cycle (control rate): they do not
// allocate unless the mode or the fault set changes (an event). onOperator() and
// onTrajectory() are events (they may allocate; the trajectory check builds the plan).

#include <array>
#include <cstdint>
#include <limits>
#include <set>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pkm/control/trajectory_check.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/types.hpp"
#include "pkm/model/mechanism.hpp"
#include "stack_mode.hpp"
#include "trajectory_request.hpp"

namespace pkm::svc {

struct SupervisorConfig {
  double sigma_warn = 2.0;           ///< rad/m: sigma_min(G^T) below this raises a warning
  double sigma_hold = 1.0;           ///< rad/m: below this the supervisor holds
  double residual_limit = 0.01;      ///< rad: encoder-consistency residual above this: ESTOP
  double chain_margin = 0.05;        ///< min |sin(phi_i - theta_i)| (workspace limit): HOLD
  double heartbeat_period = 0.1;     ///< s between supervisor_state heartbeats
  double singularity_period = 0.01;  ///< s between singularity samples (100 Hz)
};

/// The peers the supervisor watches, in the order of PeerLiveness.
enum class Peer : std::uint8_t { kGateway = 0, kEstimator = 1, kController = 2 };
inline constexpr std::size_t kNumPeers = 3;
/// alive[Peer]: its writers' liveliness is asserted or its samples keep arriving.
using PeerLiveness = std::array<bool, kNumPeers>;

/// The estimator's sample (ee_state) as the supervisor uses it.
struct EstimateSample {
  bool valid = false;
  Eigen::Vector2d X = Eigen::Vector2d::Zero();  ///< m
  kin::JointVector theta;                       ///< ambient angles Theta; size 2N when usable
  double residual = 0.0;                        ///< rad, encoder-consistency residual
  long long time_ns = 0;                        ///< stamp of the joint_state it derives from
};

/// The supervisor's reaction to one faulted drive (the drive fault table above).
enum class DriveFaultReaction : std::uint8_t { kDegraded, kFault };
struct DriveFaultClass {
  DriveFaultReaction reaction = DriveFaultReaction::kDegraded;
  const char* text = "drive fault";  ///< static storage
};
/// The drive fault table, for a drive_status fault_code ((source << 16) | code).
DriveFaultClass driveFaultReaction(std::uint32_t fault_code) noexcept;

/// What a call did with its input.
enum class SupervisorStatus : std::uint8_t {
  kOk = 0,
  kRejected,  ///< malformed input (counted by the node); nothing changed
};

/// A mode change or a trajectory rejection, for the node's log (outside the core).
struct SupervisorNote {
  enum class Kind : std::uint8_t { kModeChange, kTrajectoryRejected } kind = Kind::kModeChange;
  Mode from = Mode::kInit;
  Mode to = Mode::kInit;
  std::string text;  ///< the reason (mode change) or the whole rejection sentence
};

class SupervisorCore {
 public:
  /// Configure-time (may throw). limits: the controller's trajectory limits; their
  /// min_singular_value is raised to sigma_hold.
  SupervisorCore(const model::Mechanism& m, const SupervisorConfig& cfg,
                 const ctl::TrajectoryLimits& limits);

  /// Operator command (an event). kRejected for an action out of range, or a joint to mark
  /// or clear that is not actuated.
  SupervisorStatus onOperator(OperatorAction action, int joint, const PeerLiveness& alive);
  /// The joints whose drive reports a fault in the newest joint_state, and (when known, else
  /// empty or 0) each one's drive_status fault_code: the drive fault table decides between
  /// DEGRADED and FAULT. kRejected when codes is neither empty nor of the joints' size.
  SupervisorStatus onDriveFaults(std::span<const int> faulted_joints,
                                 std::span<const std::uint32_t> fault_codes = {});
  /// The newest estimate: singularity margin, workspace and residual. kRejected for an
  /// invalid, wrongly sized or non-finite one.
  SupervisorStatus onEstimate(const EstimateSample& e, const PeerLiveness& alive);
  /// A trajectory request (an event): checked against the active actuation's singular set.
  /// Requests with id 0 or an id seen before are ignored (kOk, nothing changes).
  SupervisorStatus onTrajectory(const TrajectoryRequest& request);
  /// Liveness of the peers: a peer lost stops the stack.
  void watchPeers(const PeerLiveness& alive);

  Mode mode() const { return mode_; }
  const std::string& reason() const { return reason_; }  ///< at most 255 characters
  std::uint32_t acceptedTrajectory() const { return accepted_; }
  std::uint32_t rejectedTrajectory() const { return rejected_; }
  const std::vector<int>& activeJoints() const { return active_joints_; }
  const kin::Geometry& activeGeometry() const { return active_; }
  double sigmaMin() const { return sigma_; }  ///< rad/m, of the active G^T at the estimate
  double condition() const { return cond_; }
  bool running() const { return running_; }
  const SupervisorConfig& config() const { return cfg_; }

  /// True once after anything the published state shows changed (publish it now).
  bool takeChanged() {
    const bool d = changed_;
    changed_ = false;
    return d;
  }
  /// The notes since the last call, oldest first; the caller clears them after logging.
  std::vector<SupervisorNote>& notes() { return notes_; }

  static const char* peerName(Peer p);

 private:
  void setMode(Mode mode, const std::string& why);
  bool stopped() const { return mode_ == Mode::kEstop || mode_ == Mode::kFault; }
  Mode normalMode() const;
  void setActive(const std::vector<int>& joints);
  void updateFaults(const std::set<int>& now_faulted, const std::string& why);
  void refreshFaults(const std::string& why);
  const char* missingPeer(const PeerLiveness& alive) const;

  struct PeerWatch {
    bool seen = false;
    bool reported = false;  ///< its loss is in the reason already
  };

  model::Mechanism m_;
  SupervisorConfig cfg_;
  ctl::TrajectoryLimits limits_;
  kin::Geometry full_, active_;
  std::array<PeerWatch, kNumPeers> peers_{};
  std::vector<int> active_joints_;
  std::set<int> faulted_, operator_faulted_, drive_faulted_;
  std::set<std::uint32_t> seen_ids_;
  /// Per ambient joint: the FAULT-class code last reported (0: none), acknowledged or not.
  std::array<std::uint32_t, kin::kMaxJoints> fault_class_code_{};
  std::vector<SupervisorNote> notes_;
  Mode mode_ = Mode::kInit;
  std::string reason_ = "waiting for the gateway and the estimator";
  std::uint32_t accepted_ = 0, rejected_ = 0;
  Eigen::Vector2d X_now_ = Eigen::Vector2d::Zero();
  double sigma_ = 0.0, cond_ = 0.0;
  long long now_ns_ = 0, plan_end_ns_ = 0;
  bool ready_inputs_ = false, running_ = false, changed_ = true;
};

}  // namespace pkm::svc
