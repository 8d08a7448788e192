#pragma once
// The CiA 402 power drive system state machine: the states as the statusword 6041h shows them,
// the commands of the controlword 6040h, and the objects of cyclic synchronous torque mode.
// Statusword (mask -> value):      Controlword commands (mask -> value):
//   not ready to switch on 0x4F -> 0x00     shutdown                 0x87 -> 0x06  (T2, T6, T8)
//   switch on disabled     0x4F -> 0x40     switch on                0x8F -> 0x07  (T3)
//   ready to switch on     0x6F -> 0x21     switch on + enable op.   0x8F -> 0x0F  (T3 + T4)
//   switched on            0x6F -> 0x23     disable voltage          0x82 -> 0x00  (T7, T9, T10,
//   T12) operation enabled      0x6F -> 0x27     quick stop               0x86 -> 0x02  (T7, T10,
//   T11) quick stop active      0x6F -> 0x07     disable operation        0x8F -> 0x07  (T5) fault
//   reaction active  0x4F -> 0x0F     enable operation         0x8F -> 0x0F  (T4, T16) fault 0x4F
//   -> 0x08     fault reset              bit 7 rising edge (T15)

#include <cstdint>

namespace pkm::canopen {

namespace od {  // object indices (CiA 301 communication area, CiA 402 drive profile)
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kCommunicationCyclePeriod = 0x1006;  ///< us
inline constexpr std::uint16_t kSyncCounterOverflow = 0x1019;       ///< 0: SYNC without counter
inline constexpr std::uint16_t kDeviceName = 0x1008;
inline constexpr std::uint16_t kConsumerHeartbeatTime = 0x1016;  ///< sub 1..: node << 16 | ms
inline constexpr std::uint16_t kProducerHeartbeatTime = 0x1017;  ///< ms
inline constexpr std::uint16_t kIdentity = 0x1018;
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOption = 0x605A;
inline constexpr std::uint16_t kShutdownOption = 0x605B;
inline constexpr std::uint16_t kDisableOperationOption = 0x605C;
inline constexpr std::uint16_t kFaultReactionOption = 0x605E;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;    ///< INTEGER32, increments
inline constexpr std::uint16_t kVelocityActual = 0x606C;    ///< INTEGER32, increments/s
inline constexpr std::uint16_t kTargetTorque = 0x6071;      ///< INTEGER16, per mille of 6076h
inline constexpr std::uint16_t kMaxTorque = 0x6072;         ///< UNSIGNED16, per mille of 6076h
inline constexpr std::uint16_t kMotorRatedTorque = 0x6076;  ///< UNSIGNED32, mN m
inline constexpr std::uint16_t kTorqueActual = 0x6077;      ///< INTEGER16, per mille of 6076h
inline constexpr std::uint16_t kSupportedDriveModes = 0x6502;
}  // namespace od

inline constexpr std::uint32_t kDeviceTypeServoDrive = 0x00020192;  ///< 402 profile, servo drive
inline constexpr std::int8_t kModeCyclicSynchronousTorque = 10;

enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< a statusword that matches no state
};
const char* toString(Cia402State s);

/// The state a statusword shows.
Cia402State stateFromStatusword(std::uint16_t statusword);
/// The statusword bits 0..6 that show a state (bit 4 voltage enabled is left to the device).
std::uint16_t statusBits(Cia402State s);

namespace statusword {
inline constexpr std::uint16_t kReadyToSwitchOn = 0x0001;
inline constexpr std::uint16_t kSwitchedOn = 0x0002;
inline constexpr std::uint16_t kOperationEnabled = 0x0004;
inline constexpr std::uint16_t kFault = 0x0008;
inline constexpr std::uint16_t kVoltageEnabled = 0x0010;
inline constexpr std::uint16_t kQuickStop = 0x0020;  ///< 0: quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 0x0040;
inline constexpr std::uint16_t kWarning = 0x0080;
inline constexpr std::uint16_t kRemote = 0x0200;
inline constexpr std::uint16_t kTargetReached = 0x0400;
inline constexpr std::uint16_t kInternalLimit = 0x0800;
}  // namespace statusword

namespace controlword {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;  ///< also "switch on + enable"
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kDisableOperation = 0x0007;
inline constexpr std::uint16_t kFaultReset = 0x0080;
}  // namespace controlword

enum class Cia402Command : std::uint8_t {
  kNone,  ///< a pattern that is no command (e.g. bit 7 held)
  kShutdown,
  kSwitchOn,         ///< also "disable operation" (same bits)
  kEnableOperation,  ///< also "switch on + enable operation"
  kDisableVoltage,
  kQuickStop,
};
const char* toString(Cia402Command c);

/// The command bits 0..3 and 7 of a controlword carry (bit 7 set: kNone; the fault reset edge
/// is detected by the device from consecutive controlwords).
Cia402Command commandFromControlword(std::uint16_t controlword);

}  // namespace pkm::canopen
