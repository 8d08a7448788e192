#pragma once
// The samples of the stack's topics as the cores and the gateway use them: plain types, no
// DDS, no IDL. libs/dds/convert.hpp turns the IDL samples into these and back (the one place
// besides the nodes that knows the IDL types). Views (std::span) point into the sample they
// came from and live as long as it does. The enum values are those of the IDL's, so that
// conversion is by value; a value from the wire outside the range is held as it is and
// refused by the code that receives it.

#include <cstdint>
#include <span>

#include "stack_mode.hpp"

namespace pkm::svc {

/// A drive's state in joint_state and drive_status (the IDL's DriveState).
enum class DriveState : std::uint32_t {
  kDisabled = 0,
  kEnabled = 1,
  kQuickStop = 2,
  kFault = 3,
};

/// The cycle a sample belongs to: the gateway's cycle and clock (CycleStamp).
struct Stamp {
  std::uint64_t cycle = 0;
  long long time_ns = 0;
};

/// drive_command as the gateway's guard checks it.
struct DriveCommandView {
  Stamp stamp;
  std::span<const int> joints;     ///< ambient index of each drive
  std::span<const double> torque;  ///< N m at the joint
};

/// operator_command as the gateway and the supervisor take it.
struct OperatorCommandSample {
  std::uint64_t sequence_number = 0;
  OperatorAction action = OperatorAction::kEnable;  ///< may hold a value out of range
  int joint = -1;                                   ///< for kMarkFaulted / kClearFaulted
};

/// The gateway's joint_state of one cycle (the joints are fixed at configure time).
struct JointStateOut {
  Stamp stamp;
  std::span<const double> position;  ///< rad
  std::span<const double> velocity;  ///< rad/s
  std::span<const double> torque;    ///< N m applied during the last cycle
  std::span<const DriveState> state;
};

/// The gateway's drive_status (see the IDL for each field's meaning).
struct DriveStatusOut {
  long long time_ns = 0;
  std::uint64_t cycle = 0;
  std::span<const DriveState> state;
  std::span<const std::uint32_t> fault_code;
  bool watchdog_tripped = false;
  std::uint64_t rejected_commands = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t cycles = 0;
  double latency_p50_us = 0, latency_p99_us = 0, latency_p999_us = 0, latency_max_us = 0;
  std::uint64_t late_cycles = 0;
  const char* message = "";
  const char* last_rejection = "";  ///< empty: none yet
  std::uint64_t last_rejected_command_cycle = 0;
  std::uint64_t last_rejection_cycle = 0;
  std::uint64_t last_command_cycle = 0;
};

/// The controller's controller_status.
struct ControllerStatusOut {
  Stamp stamp;  ///< of the ee_state of the cycle
  Mode mode = Mode::kInit;
  std::uint32_t trajectory_id = 0;
  double error_x = 0, error_y = 0;  ///< m
  double rms_error = 0, max_error = 0;
  std::uint64_t cycles = 0, saturated_cycles = 0, rejected_inputs = 0;
};

/// The supervisor's supervisor_state.
struct SupervisorStateOut {
  long long time_ns = 0;
  std::uint64_t sequence_number = 0;
  Mode mode = Mode::kInit;
  std::span<const int> active_joints;
  std::uint32_t accepted_trajectory = 0, rejected_trajectory = 0;
  const char* reason = "";  ///< at most 255 characters are sent
};

/// The supervisor's singularity status.
struct SingularityOut {
  Stamp stamp;  ///< of the ee_state it derives from
  double sigma_min = 0, condition = 0, sigma_warn = 0, sigma_hold = 0;
  bool warning = false, hold = false;
};

}  // namespace pkm::svc
