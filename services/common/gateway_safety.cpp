#include "gateway_safety.hpp"

#include <cmath>

namespace pkm::svc {

const char* toString(CommandVerdict v) {
  switch (v) {
    case CommandVerdict::kAccepted:
      return "accepted";
    case CommandVerdict::kWrongSize:
      return "wrong size";
    case CommandVerdict::kWrongJoints:
      return "wrong joints";
    case CommandVerdict::kNonFinite:
      return "non-finite torque";
    case CommandVerdict::kHostile:
      return "torque far above the limit";
    case CommandVerdict::kStale:
      return "stale";
    case CommandVerdict::kFuture:
      return "from the future";
    case CommandVerdict::kRepeated:
      return "repeated";
  }
  return "unknown";
}

std::string describeRejection(std::string_view why, std::uint64_t command_cycle,
                              std::uint64_t at_cycle) {
  return std::string(why) + ": command for cycle " + std::to_string(command_cycle) + " at cycle " +
         std::to_string(at_cycle);
}

namespace {
std::string formatRejection(const Event& e) {
  return std::string(e.text) + ": " +
         describeRejection(toString(static_cast<CommandVerdict>(static_cast<int>(e.a))),
                           static_cast<std::uint64_t>(e.b), e.cycle);
}
}  // namespace

void logRejection(EventLog& log, const Rejection& r) {
  log.push(Level::kWarn, "drive_command rejected", r.at_cycle, static_cast<double>(r.verdict),
           static_cast<double>(r.command_cycle), formatRejection);
}

CommandVerdict CommandGuard::check(const DriveCommandView& cmd, std::uint64_t current_cycle,
                                   kin::ActuatorVector& tau, bool& clamped) {
  auto reject = [&](CommandVerdict v) {
    ++rejected_;
    ++rejected_by_[static_cast<std::size_t>(v)];
    last_rejection_ = {v, cmd.stamp.cycle, current_cycle};
    return v;
  };
  const int n = limits_.num_drives;
  if (static_cast<int>(cmd.torque.size()) != n || static_cast<int>(cmd.joints.size()) != n) {
    return reject(CommandVerdict::kWrongSize);
  }
  for (int k = 0; k < n; ++k) {
    if (cmd.joints[static_cast<std::size_t>(k)] != limits_.joint[static_cast<std::size_t>(k)]) {
      return reject(CommandVerdict::kWrongJoints);
    }
  }
  const std::uint64_t c = cmd.stamp.cycle;
  if (c > current_cycle) return reject(CommandVerdict::kFuture);
  if (current_cycle - c >= static_cast<std::uint64_t>(limits_.stale_cycles)) {
    return reject(CommandVerdict::kStale);
  }
  if (has_applied_ && c <= last_applied_cycle_) return reject(CommandVerdict::kRepeated);
  for (int k = 0; k < n; ++k) {
    const double t = cmd.torque[static_cast<std::size_t>(k)];
    if (!std::isfinite(t)) return reject(CommandVerdict::kNonFinite);
    if (std::fabs(t) > limits_.reject_factor * limits_.torque_limit[static_cast<std::size_t>(k)]) {
      return reject(CommandVerdict::kHostile);
    }
  }
  tau.resize(n);
  clamped = false;
  for (int k = 0; k < n; ++k) {
    const double lim = limits_.torque_limit[static_cast<std::size_t>(k)];
    const double t = cmd.torque[static_cast<std::size_t>(k)];
    tau(k) = std::fmax(-lim, std::fmin(lim, t));
    clamped = clamped || tau(k) != t;
  }
  has_applied_ = true;
  last_applied_cycle_ = c;
  return CommandVerdict::kAccepted;
}

bool CommandGuard::tickWatchdog(bool fresh) {
  cycles_without_command_ =
      fresh ? 0 : cycles_without_command_ + (cycles_without_command_ < (1 << 20));
  // watchdog_cycles cycles in a row without a valid command: zero torque from then on.
  const bool trip = cycles_without_command_ >= limits_.watchdog_cycles;
  if (trip && !tripped_) ++trips_;
  tripped_ = trip;
  return tripped_;
}

void CommandGuard::resetWatchdog() {
  cycles_without_command_ = 1 << 20;
  tripped_ = true;
  has_applied_ = false;
}

void LatencyHistogram::add(double us) {
  if (!(us >= 0.0)) us = 0.0;
  const int bin = us >= kBins ? kBins : static_cast<int>(us);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  if (us > max_) max_ = us;
}

double LatencyHistogram::percentile(double p) const {
  if (count_ == 0) return 0.0;
  const auto target =
      static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b <= kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= target && seen > 0) return b == kBins ? max_ : b + 1.0;
  }
  return max_;
}

void LoopLatency::published(std::uint64_t cycle, long long now_ns) {
  const std::size_t i = cycle % kWindow;
  published_ns_[i] = now_ns;
  published_cycle_[i] = cycle;
  answered_[i] = false;
}

void LoopLatency::received(std::uint64_t cycle, long long now_ns) {
  const std::size_t i = cycle % kWindow;
  if (published_cycle_[i] != cycle || answered_[i]) return;  // too old, or already counted
  answered_[i] = true;
  hist_.add(static_cast<double>(now_ns - published_ns_[i]) / 1e3);
}

}  // namespace pkm::svc
