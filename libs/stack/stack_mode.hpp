#pragma once
// The supervisor's modes and the operator's actions as plain types (DESIGN.md, "Safety
// chain"). The values are those of the IDL's Mode and OperatorAction, so that the nodes
// convert by value; a value from the wire outside the range is held as it is and refused by
// the core that receives it.

#include <cstdint>

namespace pkm::svc {

enum class Mode : std::uint32_t {
  kInit = 0,
  kReady = 1,
  kRunning = 2,
  kDegraded = 3,
  kHold = 4,
  kEstop = 5,
  kFault = 6,
};
inline constexpr std::uint32_t kLastMode = static_cast<std::uint32_t>(Mode::kFault);

/// "INIT", "READY", ..., "?" for a value out of range.
const char* modeName(Mode m) noexcept;

enum class OperatorAction : std::uint32_t {
  kEnable = 0,
  kDisable = 1,
  kHold = 2,
  kEstop = 3,
  kReset = 4,
  kMarkFaulted = 5,
  kClearFaulted = 6,
};
inline constexpr std::uint32_t kLastOperatorAction =
    static_cast<std::uint32_t>(OperatorAction::kClearFaulted);

}  // namespace pkm::svc
