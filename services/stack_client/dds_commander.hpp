#pragma once
// The commander's side of the operator and trajectory protocol (services/README.md,
// "Trajectories and modes"), shared by pkm enable/estop/..., pkm move/circle and
// pkm launch --demo.
//
// Operator commands: an OperatorCommand with a fresh sequence number (wall clock, ns) on
// pkm/operator_command (reliable). First the commander waits until a supervisor is there (a
// SupervisorState has arrived and the command writer is matched); it then writes the command
// and re-sends the same sample (same sequence number, so receivers drop the repeat) every
// 0.25 s until a SupervisorState received after the first write reflects it:
//   enable  -> mode READY, RUNNING or DEGRADED (operational; an ESTOP / FAULT needs a reset)
//   hold    -> mode HOLD                       estop   -> mode ESTOP
//   reset   -> mode neither ESTOP nor FAULT    (disable: READY or INIT; no command sends it)
//   fault --joint J          -> J not in active_joints
//   fault --clear --joint J  -> J in active_joints
// enable and disable also need the gateway's word, since the drives are its business and the
// supervisor's mode does not change with them: the newest DriveStatus (reliable,
// transient-local) must show every drive taken (enable: none DISABLED, at least one ENABLED or
// QUICK_STOP; disable: none ENABLED or QUICK_STOP). A gateway that missed the first copy
// (its reader matched after the supervisor's) gets a later one.
// Trajectories: a Trajectory with a fresh id (above any id the supervisor or the controller
// has shown, and above a floor from the wall clock, since the supervisor ignores ids it has
// seen) on pkm/trajectory (reliable, transient-local); the verdict is the first
// SupervisorState with accepted_trajectory == id or rejected_trajectory == id.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pkm/dds/endpoint.hpp"

namespace pkm::stack_client {

/// True if state s shows that the operator action on joint has taken effect (table above).
bool reflectsOperatorAction(msg::OperatorAction action, int joint, const msg::SupervisorState& s);

/// True if the gateway's status s shows that enable / disable has taken effect (table above);
/// true for every other action.
bool gatewayReflects(msg::OperatorAction action, const msg::DriveStatus& s);

struct OperatorResult {
  msg::SupervisorState state;  ///< the state that reflects the command
  std::uint64_t sequence_number = 0;
  int sends = 0;  ///< how many times the sample was written
};

struct Verdict {
  std::uint32_t id = 0;
  bool accepted = false;
  std::string reason;  ///< the supervisor's, when rejected
  msg::SupervisorState state;
};

class Commander {
 public:
  /// timeout: how long each step waits (supervisor discovery, confirmation, verdict).
  Commander(dds::Participant& participant, std::chrono::milliseconds timeout);

  /// Waits for the supervisor (throws std::runtime_error with a clear line if none answers),
  /// sends the command and waits for a state that reflects it (throws on timeout).
  OperatorResult operate(msg::OperatorAction action, int joint = -1);

  /// Waits for the supervisor and returns a fresh id: above any trajectory id it shows and
  /// controller_trajectory_id (the newest id the caller has seen in ControllerStatus), and
  /// at least the wall-clock floor (tenths of a second since unix time 1.7e9).
  std::uint32_t freshTrajectoryId(std::uint32_t controller_trajectory_id = 0);

  /// Submits the trajectory (with a fresh id if its id is 0) and waits for the verdict
  /// (throws if none comes within the timeout).
  /// readers: the trajectory's readers that must have matched before it goes out (the
  /// supervisor, 1; with a controller on the domain, 2); each of them acknowledges it before
  /// submit returns an accepted verdict.
  Verdict submit(msg::Trajectory trajectory, int readers = 1);

  /// Every wait ends early (as on a timeout) once *stop is set.
  void setStop(const std::atomic<bool>* stop) { stop_ = stop; }

  /// The newest SupervisorState (after operate/submit or waitForSupervisor).
  const std::optional<msg::SupervisorState>& lastState() const { return last_state_; }

  /// Blocks until a SupervisorState has arrived and the writer is matched; throws if not.
  msg::SupervisorState waitForSupervisor(dds::WriterBase& writer, const char* what);

  /// Waits up to the timeout for a state satisfying pred; the newest state in any case.
  template <class Pred>
  std::optional<msg::SupervisorState> waitForState(Pred pred);

 private:
  bool pollState(std::chrono::steady_clock::time_point until);

  dds::Participant& participant_;
  std::chrono::milliseconds timeout_;
  dds::Reader<msg::SupervisorState> state_reader_;
  std::optional<dds::Writer<msg::OperatorCommand>> op_writer_;
  std::optional<dds::Writer<msg::Trajectory>> traj_writer_;
  std::optional<dds::Reader<msg::DriveStatus>> status_reader_;
  std::optional<msg::DriveStatus> last_status_;
  std::optional<msg::SupervisorState> last_state_;
  const std::atomic<bool>* stop_ = nullptr;
};

template <class Pred>
std::optional<msg::SupervisorState> Commander::waitForState(Pred pred) {
  const auto until = std::chrono::steady_clock::now() + timeout_;
  if (last_state_ && pred(*last_state_)) return last_state_;
  while (pollState(until)) {
    if (pred(*last_state_)) return last_state_;
  }
  return std::nullopt;
}

}  // namespace pkm::stack_client
