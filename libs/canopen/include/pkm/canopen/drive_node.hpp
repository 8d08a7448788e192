#pragma once
// One emulated CiA 402 servo drive as it appears on the bus (the drive emulator runs three):
// an object dictionary (communication area and the drive objects of cyclic synchronous torque
// mode), an SDO server, the NMT slave state machine (boot-up, pre-operational, operational,
// stopped; reset node / communication restore the defaults), RPDOs latched and actuated at
// SYNC, TPDOs sent at SYNC by their transmission type, a heartbeat producer (1017h), a heartbeat
// consumer of the master (1016h: a silent master is a fault, EMCY 0x8130), EMCY on every fault
// and on the fault reset, and the CiA 402 device state machine. PDO mapping follows the rules
// of CiA 301: a mapping can be changed only while its PDO is disabled (COB-ID bit 31) and its
// sub 0 is 0, entries must exist, be mappable and fit in eight bytes.
// The default mapping (before a master configures it) is the CiA 402 default style:
// RPDO1 = {6040h}, TPDO1 = {6041h}, TPDO2 = {6041h, 6064h}, both TPDOs on every SYNC.
// The physics is not here: the emulator reads the commanded torque and state after sync() and
// writes the actual values before sendTpdos().
// configure() allocates; everything else is real-time safe. Not copyable or movable (the object
// dictionary's checks refer to the node).

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "pkm/canopen/cia402_device.hpp"
#include "pkm/canopen/drive_scaling.hpp"
#include "pkm/canopen/emcy.hpp"
#include "pkm/canopen/frame.hpp"
#include "pkm/canopen/heartbeat_consumer.hpp"
#include "pkm/canopen/nmt.hpp"
#include "pkm/canopen/object_dictionary.hpp"
#include "pkm/canopen/pdo.hpp"
#include "pkm/canopen/sdo_server.hpp"

namespace pkm::canopen {

struct DriveNodeOptions {
  int node_id = 1;
  std::string name = "pkm emulated servo drive";
  double rated_torque = 1.0;  ///< N m (6076h in mN m)
};

class Cia402DriveNode {
 public:
  Cia402DriveNode() = default;
  Cia402DriveNode(const Cia402DriveNode&) = delete;
  Cia402DriveNode& operator=(const Cia402DriveNode&) = delete;

  void configure(const DriveNodeOptions& options);
  /// Power on (or reset node): defaults, boot-up message, pre-operational.
  void powerOn(std::int64_t now_ns, FrameSink& out);

  /// A frame from the bus. SYNC is not handled here (see sync()), so that the emulator steps
  /// its physics between sync() and sendTpdos().
  void onFrame(const Frame& f, std::int64_t now_ns, FrameSink& out);
  /// SYNC: actuates the latched RPDOs (controlword -> state machine, target torque). counter:
  /// the SYNC's counter byte (0: none); with 1019h set, the TPDOs echo its two low bits in
  /// statusword bits 14-15 (manufacturer-specific), for the master to match them to this SYNC.
  void sync(std::int64_t now_ns, FrameSink& out, std::uint8_t counter = 0);
  /// Sends the TPDOs due at this SYNC (NMT operational only).
  void sendTpdos(FrameSink& out);
  /// Heartbeats (produced, consumed), SDO server timeout, fault reaction completion.
  void poll(std::int64_t now_ns, FrameSink& out);

  /// Actual values for the next TPDOs.
  void setActual(std::int32_t position_counts, std::int32_t velocity_counts_per_s,
                 std::int16_t torque_permille);

  // What the physics reads.
  Cia402State state() const { return fsm_.state(); }
  NmtState nmtState() const { return nmt_; }
  bool followsCommand() const { return fsm_.followsCommand() && nmt_ == NmtState::kOperational; }
  bool quickStopActive() const { return fsm_.state() == Cia402State::kQuickStopActive; }
  /// Target torque 6071h limited to +-6072h, per mille.
  std::int16_t commandedTorque() const;
  std::int16_t maxTorque() const;
  /// The quick stop with option 1..4 is finished (the emulator decides when the motor rests).
  void quickStopDone(std::int64_t now_ns, FrameSink& out);
  int node() const { return opt_.node_id; }
  const ObjectDictionary& dictionary() const { return od_; }
  ObjectDictionary& dictionary() { return od_; }

  // Fault injection.
  void injectFault(std::uint16_t code, std::int64_t now_ns, FrameSink& out);  ///< fault + EMCY
  void sendEmcy(std::uint16_t code, FrameSink& out);                          ///< EMCY only
  /// Sends and receives nothing (a cut cable); it still watches the master's heartbeat.
  void setSilent(bool silent) { silent_ = silent; }
  void setHeartbeatMuted(bool muted) { heartbeat_muted_ = muted; }
  void setRefuseEnable(bool refuse) { fsm_.setRefuseEnable(refuse); }
  void setFaultPersists(bool persists) { fsm_.setFaultPersists(persists); }
  bool silent() const { return silent_; }

  std::uint64_t syncs() const { return syncs_; }
  std::uint64_t pdoErrors() const { return pdo_errors_; }

 private:
  void buildDictionary();
  void restoreCommunicationDefaults();
  void addPdo(bool receive, int n, std::uint32_t cob_id, std::uint8_t type,
              std::initializer_list<std::uint32_t> mapping);
  std::uint32_t checkMappingCount(std::uint16_t mapping_index, std::uint64_t count) const;
  std::uint32_t checkMappingEntry(std::uint16_t mapping_index, std::uint8_t sub,
                                  std::uint64_t v) const;
  std::uint32_t checkCobId(std::uint16_t comm_index, std::uint64_t v) const;
  bool pdoMapping(std::uint16_t mapping_index, PdoMapping& m) const;
  void applyControlword(std::uint16_t cw, std::int64_t now_ns, FrameSink& out);
  void afterTransition(int transition, std::int64_t now_ns, FrameSink& out);
  void leaveOperational(std::int64_t now_ns, FrameSink& out);
  void faultNow(std::uint16_t code, std::uint8_t reg, std::int64_t now_ns, FrameSink& out);
  void send(const Frame& f, FrameSink& out);

  DriveNodeOptions opt_;
  ObjectDictionary od_;
  ObjectDictionary defaults_;
  SdoServer sdo_{od_, 1};
  Cia402Device fsm_;
  HeartbeatConsumer master_hb_;
  NmtState nmt_ = NmtState::kBootUp;
  // RPDO1..4 latched data (synchronous: actuated at SYNC)
  std::array<Frame, 4> rpdo_latch_{};
  std::array<bool, 4> rpdo_pending_{};
  std::uint64_t syncs_ = 0, pdo_errors_ = 0;
  std::uint8_t sync_counter_ = 0;  ///< of the last SYNC
  std::int64_t next_heartbeat_ = 0;
  std::int64_t now_ns_ = 0;
  bool silent_ = false, heartbeat_muted_ = false, configured_ = false;
  bool fault_reaction_pending_ = false;
  struct NullSink : FrameSink {
    bool push(const Frame&) override { return false; }
  } null_sink_;
  FrameSink* sink_ = &null_sink_;  ///< set during a call, for writes that act (controlword by SDO)
};

}  // namespace pkm::canopen
