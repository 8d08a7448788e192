#pragma once
// The gateway's safety rules (DESIGN.md, "Safety chain"), shared by the sim gateway and the
// drive gateway: the last line of defence, whatever the rest of the stack does.
//  - a command is accepted only if it is well formed, finite, for the right joints, fresh
//    (computed from one of the last `stale_cycles` joint_states), not a repeat, and not
//    hostile (|tau| above reject_factor x the drive's limit); accepted torques are clamped;
//  - a watchdog that counts cycles itself (not DDS deadline callbacks) sets zero torque after
//    `watchdog_cycles` cycles without a valid command.
// Everything here is real-time safe.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "event_log.hpp"
#include "pkm/kinematics/types.hpp"
#include "stack_samples.hpp"

namespace pkm::svc {

enum class CommandVerdict : std::uint8_t {
  kAccepted,
  kWrongSize,
  kWrongJoints,
  kNonFinite,
  kHostile,   ///< |tau| far above the limit: rejected, not clamped
  kStale,     ///< computed from an old joint_state
  kFuture,    ///< claims a cycle the gateway has not published
  kRepeated,  ///< the cycle of a command already applied
};
/// The verdict in words ("stale", "non-finite torque", ...), a string literal.
const char* toString(CommandVerdict v);

/// Why a command was rejected, for a reader who does not know the codes:
/// "stale: command for cycle 2184 at cycle 2186". `why` is toString(verdict).
std::string describeRejection(std::string_view why, std::uint64_t command_cycle,
                              std::uint64_t at_cycle);

/// The last command the guard rejected.
struct Rejection {
  CommandVerdict verdict = CommandVerdict::kAccepted;  ///< kAccepted: none yet
  std::uint64_t command_cycle = 0;                     ///< the command's stamp
  std::uint64_t at_cycle = 0;                          ///< the gateway's cycle then
};

struct SafetyLimits {
  int num_drives = 0;
  std::array<int, kin::kMaxJoints> joint{};            ///< ambient index of each drive
  std::array<double, kin::kMaxJoints> torque_limit{};  ///< N m
  double reject_factor = 2.0;
  int stale_cycles = 2;
  int watchdog_cycles = 5;
};

class CommandGuard {
 public:
  explicit CommandGuard(const SafetyLimits& limits) : limits_(limits) {}

  /// Checks cmd against the current cycle (the newest joint_state published). On kAccepted,
  /// tau receives the clamped torques and `clamped` tells whether any was clamped.
  CommandVerdict check(const DriveCommandView& cmd, std::uint64_t current_cycle,
                       kin::ActuatorVector& tau, bool& clamped);

  /// Once per cycle: true while the watchdog holds zero torque (no valid command for
  /// watchdog_cycles cycles in a row). `fresh` says whether a valid command arrived this cycle.
  bool tickWatchdog(bool fresh);
  void resetWatchdog();
  bool tripped() const { return tripped_; }
  std::uint64_t trips() const { return trips_; }
  std::uint64_t rejected() const { return rejected_; }
  const std::array<std::uint64_t, 8>& rejectedBy() const { return rejected_by_; }
  const Rejection& lastRejection() const { return last_rejection_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  SafetyLimits limits_;
  bool has_applied_ = false;
  std::uint64_t last_applied_cycle_ = 0;
  int cycles_without_command_ = 1 << 20;  ///< starts tripped: no command yet
  bool tripped_ = true;
  std::uint64_t trips_ = 0;
  std::uint64_t rejected_ = 0;
  std::array<std::uint64_t, 8> rejected_by_{};
  Rejection last_rejection_;
};

/// The warning for a rejected command, in words, through the log (real-time safe: the text
/// is composed by the logger thread): "cycle 2186: drive_command rejected: stale: command for
/// cycle 2184 at cycle 2186".
void logRejection(EventLog& log, const Rejection& r);

/// Loop latency histogram: 1 us bins up to 20 ms, fixed storage, O(1) insert.
class LatencyHistogram {
 public:
  void add(double microseconds);
  std::uint64_t count() const { return count_; }
  double percentile(double p) const;  ///< us (bin upper edge), 0 when empty
  double max() const { return max_; }

 private:
  static constexpr int kBins = 20000;
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

/// The loop latency of each cycle: joint_state k published -> the first valid drive_command
/// of cycle k received, whenever it arrives (a command that misses its cycle's deadline is
/// counted too, at its real latency), for commands up to kWindow cycles old.
class LoopLatency {
 public:
  static constexpr std::uint64_t kWindow = 16;
  void published(std::uint64_t cycle, long long now_ns);
  /// An accepted command computed from joint_state `cycle`.
  void received(std::uint64_t cycle, long long now_ns);
  const LatencyHistogram& histogram() const { return hist_; }

 private:
  LatencyHistogram hist_;
  std::array<long long, kWindow> published_ns_{};
  std::array<std::uint64_t, kWindow> published_cycle_{};
  std::array<bool, kWindow> answered_{};
};

}  // namespace pkm::svc
