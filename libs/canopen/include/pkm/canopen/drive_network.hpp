#pragma once
// The CANopen master of a set of CiA 402 drives in cyclic synchronous torque mode (6060h = 10),
// as the drive gateway runs it. Sans-I/O: frames come in through onFrame(), go out through a
// FrameSink, and time is an argument, so that tests drive it with virtual time.
//
// Start-up (start(), then poll() until booted()): NMT "enter pre-operational" to all nodes, then
// per drive an SDO script that finds the drive in any state and brings it to a known one:
//   read 1000h (must be a CiA 402 device), 1008h (name, segmented), 6041h, 603Fh;
//   controlword quick stop, then, for a drive found in operation enabled or quick stop active
//   (its axis may be moving), wait until it is at rest: 6041h and 606Ch polled every
//   rest_poll_ns until the drive left quick stop active by itself (605Ah 1..3: ramp done) or
//   |606Ch| <= rest_velocity, bounded by rest_timeout_ns (still moving then: the start-up
//   fails with abort 08000022h at 606Ch and the drive stays braking in quick stop; a drive
//   without 606Ch is disabled at the bound); then disable voltage (-> switch on disabled; a
//   fault stays a fault unless reset_faults_at_startup); 6060h = 10, 605Ah, 6076h (must match
//   rated_torque), 6072h (max torque from the joint's limit), 6071h = 0, 1006h, 1017h, 1016h:1 (the
//   drive watches the master's heartbeat); PDO mapping, each PDO disabled (COB-ID bit 31) before it
//   is mapped and re-enabled after:
//     RPDO1 0x200+node, synchronous: 6040h controlword (16) + 6071h target torque (16): 4 bytes
//     TPDO1 0x180+node, every SYNC: 6041h statusword (16) + 6064h position (32) + 6077h torque
//           (16): 8 bytes;  RPDO2..4 and TPDO2..4 disabled;
//   read back 6061h (must be 10); NMT start.
// Cyclic (beginCycle / onFrame / endCycle): one RPDO per drive then SYNC; each drive answers
// the SYNC with its TPDO. Every TPDO is matched to its SYNC: one that comes while no cycle is
// open (after endCycle, before the next beginCycle: the gateway receives what is pending
// before it sends the next SYNC) is late, and with sync_counter (1019h) each SYNC carries a
// counter whose two low bits the drive echoes in statusword bits 14-15, so that a TPDO of an
// earlier SYNC that comes after the next SYNC is late too. A late TPDO is counted
// (DriveReport::late_pdos), its data dropped, and it completes no cycle: the cycle it belonged
// to counted it missing. No SDO traffic while cyclic (only after an operator reset that has
// to reconfigure a drive). The CiA 402 state machine of each drive is run by a Cia402Sequencer
// towards the target the gateway sets.
// Supervision: heartbeat consumer per drive (a silent drive is a fault), EMCY decoded into a
// readable fault, missing or malformed TPDOs, transition timeouts (a drive that refuses to
// enable), bus-off and error passive from the controller's error frames. Faults are latched
// until reset().
// configure() allocates and throws; everything else is real-time safe.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pkm/canopen/bus_error.hpp"
#include "pkm/canopen/cia402_master.hpp"
#include "pkm/canopen/drive_scaling.hpp"
#include "pkm/canopen/emcy.hpp"
#include "pkm/canopen/frame.hpp"
#include "pkm/canopen/heartbeat_consumer.hpp"
#include "pkm/canopen/pdo.hpp"
#include "pkm/canopen/sdo_client.hpp"

namespace pkm::canopen {

inline constexpr int kMaxDrives = 16;

struct DriveConfig {
  int node_id = 1;
  int joint = -1;    ///< ambient joint index (for reports)
  std::string name;  ///< e.g. "theta1"
  DriveScaling scaling;
  double torque_limit = 0.0;  ///< N m at the joint (6072h)
};

struct NetworkConfig {
  std::vector<DriveConfig> drives;
  std::int64_t period_ns = 1'000'000;
  std::int64_t sdo_timeout_ns = 100'000'000;
  int sdo_retries = 2;
  std::int64_t boot_timeout_ns = 5'000'000'000;
  int heartbeat_period_ms = 50;                     ///< 1017h of the drives
  std::int64_t heartbeat_timeout_ns = 250'000'000;  ///< the gateway's consumer
  int master_node_id = 127;
  int master_heartbeat_period_ms = 50;    ///< the gateway's own heartbeat
  int master_heartbeat_timeout_ms = 250;  ///< 1016h of the drives
  std::int64_t transition_timeout_ns = 500'000'000;
  int missed_pdo_limit = 3;            ///< consecutive cycles without TPDO: fault
  std::int16_t quick_stop_option = 6;  ///< 605Ah: slow down, stay in quick stop active
  bool reset_faults_at_startup = false;
  /// Also map velocity actual 606Ch, in TPDO2 (4 bytes, every SYNC). Off by default: with it,
  /// three drives at 1 kHz need 1 030 bits per cycle (busLoadBudget), more than 1 Mbit/s
  /// carries; joint velocity is then the backward difference of 6064h over the SYNC period.
  /// On for fewer drives or a slower cycle.
  bool velocity_pdo = false;
  /// SYNC counter overflow value 1019h written to the drives: 0 (SYNC without data; TPDOs are
  /// matched to their SYNC by the cycle boundary only) or 2..240 (the SYNC carries a counter
  /// 1..sync_counter, CiA 301 7.2.5). With a counter the drives must echo its two low bits in
  /// statusword bits 14-15 (manufacturer-specific in CiA 402; the emulator does) of the TPDO
  /// that answers it: ASSUMED for a real drive, leave 0 for drives that cannot. Not 1 modulo 4
  /// (N and then 1 would echo the same two bits).
  int sync_counter = 0;
  /// Start-up on a moving axis (see the script above): at rest below this joint speed, rad/s.
  double rest_velocity = 0.02;
  std::int64_t rest_timeout_ns = 3'000'000'000;
  std::int64_t rest_poll_ns = 10'000'000;
};

/// Why a drive is not usable, most severe first in the order of reporting.
enum class DriveHealth : std::uint8_t {
  kOk,
  kBooting,        ///< start-up script running
  kBusOff,         ///< the controller is bus-off: no drive can be reached
  kConfigFailed,   ///< start-up script failed (absent drive, SDO abort, wrong device)
  kRebooted,       ///< the drive sent a boot-up message: its configuration is lost
  kHeartbeatLost,  ///< no heartbeat within the timeout
  kPdoMissing,     ///< no TPDO for missed_pdo_limit cycles (or malformed ones)
  kFault,          ///< the drive is in fault (reaction) / sent an EMCY
  kRefused,        ///< no progress of the state machine within the transition timeout
};
const char* toString(DriveHealth h);

/// Where a fault came from: bits 16..23 of DriveStatus.fault_code; the low 16 bits are the
/// CiA 301 emergency error code (the drive's, or the one that names the condition).
enum class FaultSource : std::uint8_t {
  kNone = 0,
  kDrive = 1,      ///< EMCY / 603Fh of the drive
  kHeartbeat = 2,  ///< 0x8130
  kPdo = 3,        ///< 0x8250 (no TPDO) / 0x8210 (length)
  kStateMachine = 4,
  kBus = 5,     ///< 0x8140 bus-off, 0x8100 transport failure (nothing can be sent)
  kConfig = 6,  ///< SDO abort code in the message
};

struct DriveFeedback {
  std::uint16_t statusword = 0;
  std::int32_t position_counts = 0;
  std::int16_t torque_permille = 0;
  std::int32_t velocity_counts = 0;  ///< 606Ch, increments/s (velocity_pdo only)
  double position = 0.0;             ///< rad at the joint
  double velocity = 0.0;             ///< rad/s at the joint (velocity_pdo only)
  double torque = 0.0;               ///< N m at the joint
  bool velocity_fresh = false;       ///< a TPDO2 since the last SYNC (velocity_pdo only)
  bool valid = false;                ///< at least one TPDO since start-up
  bool fresh = false;                ///< a TPDO since the last SYNC
};

struct DriveReport {
  DriveHealth health = DriveHealth::kBooting;
  Cia402State state = Cia402State::kUnknown;
  SequencerStatus sequencer = SequencerStatus::kMoving;
  std::uint32_t fault_code = 0;  ///< (FaultSource << 16) | code
  Emergency last_emcy;
  std::uint64_t emcy_count = 0;
  std::uint64_t missed_pdos = 0;  ///< cycles without TPDO (total)
  std::uint64_t malformed_pdos = 0;
  std::uint64_t late_pdos = 0;  ///< TPDOs of an earlier SYNC (dropped; see the header)
  std::uint32_t sdo_abort = 0;  ///< of a failed start-up
  std::uint16_t sdo_index = 0;
  std::uint8_t sdo_sub = 0;
  std::uint32_t check_value = 0;         ///< the value a start-up check rejected
  std::uint16_t initial_statusword = 0;  ///< as found at start-up
  std::array<char, 32> device_name{};    ///< 1008h
  NmtState nmt = NmtState::kBootUp;
};

/// Something worth logging / publishing, from the network to the gateway.
struct NetworkEvent {
  enum Kind : std::uint8_t {
    kBooted,  ///< a drive finished its start-up script
    kConfigFailed,
    kEmcy,
    kHeartbeatLost,
    kHeartbeatBack,
    kRebooted,
    kPdoMissing,
    kPdoMalformed,
    kPdoLate,  ///< the first late TPDO after a timely one (value: its SYNC echo, or 4: no cycle)
    kRefused,
    kDriveFault,       ///< statusword shows fault
    kBusState,         ///< value: BusState
    kTransportFailed,  ///< frames cannot be sent (value: consecutive failed cycles)
    kUnknownFrame,
  } kind = kBooted;
  int drive = -1;
  std::uint32_t value = 0;
};

/// The worst-case bus time of the cyclic traffic of a network (bus_load.hpp): per cycle SYNC
/// (no data) + one RPDO (4 bytes) and one TPDO (8 bytes) per drive; heartbeats (1 byte) of the
/// drives and the master on top.
struct BusLoadBudget {
  int frames_per_cycle = 0;
  int bits_per_cycle = 0;    ///< worst case with stuff bits
  double cyclic_load = 0.0;  ///< bits_per_cycle / (bitrate x period)
  double heartbeat_bits_per_s = 0.0;
  double total_load = 0.0;  ///< cyclic + heartbeats, average
  /// The last cyclic frame's worst-case completion after SYNC: the cyclic frames have the
  /// highest identifiers' priority (0x080..0x2FF) over the heartbeats (0x7xx), so at most one
  /// heartbeat already on the wire blocks them (non-preemptive arbitration).
  int worst_completion_bits = 0;
  int all_in_one_cycle_bits = 0;  ///< every frame including all heartbeats (a loose bound)
};
BusLoadBudget busLoadBudget(const NetworkConfig& cfg, double bitrate);
/// The highest cycle rate (Hz) at which the worst case of busLoadBudget still completes within
/// one period: bitrate / worst_completion_bits (the rate does not change the bits per cycle).
double maxCycleRate(const NetworkConfig& cfg, double bitrate);
/// Refuses (std::invalid_argument, one line with the computed load and the rate that would
/// fit) a bus whose cyclic frames may not complete within one period: more drives than the
/// configured cycle allows. Start-up only.
void requireCyclicFit(const NetworkConfig& cfg, double bitrate);

class DriveNetwork {
 public:
  /// Throws std::invalid_argument on a bad configuration (node ids, duplicates, scaling).
  void configure(const NetworkConfig& cfg);
  const NetworkConfig& config() const { return cfg_; }
  int size() const { return n_; }

  /// Start-up: NMT pre-operational to all, then the SDO scripts (run by poll()).
  void start(std::int64_t now_ns, FrameSink& out);
  /// Every drive finished its script (successfully or not).
  bool booted() const;
  /// The transport cannot send (a closed socket, a queue full cycle after cycle): like bus-off,
  /// no drive can be reached, so every drive reports kBusOff (code 0x8100) and nothing more is
  /// sent; the drives stop by themselves (6007h). reset() clears it; it latches again if the
  /// transport still fails.
  void onTransportFailure(std::uint32_t failed_cycles);
  bool transportFailed() const { return transport_latched_; }
  void onFrame(const Frame& f, std::int64_t now_ns, FrameSink& out);
  /// SDO scripts and timeouts, heartbeats (consumed and produced). Call often (>= 1 kHz is
  /// not needed; every few ms is enough).
  void poll(std::int64_t now_ns, FrameSink& out);

  void setTarget(int k, DriveTarget t, std::int64_t now_ns) {
    drives_[idx(k)].seq.setTarget(t, now_ns);
  }
  DriveTarget target(int k) const { return drives_[idx(k)].seq.target(); }
  /// Operator reset: clears latched faults whose cause is gone, sends a fault reset edge to
  /// drives in fault, restarts the script of drives that lost their configuration.
  void reset(std::int64_t now_ns, FrameSink& out);

  /// One cycle: RPDO of every operational drive (controlword from its sequencer, target
  /// torque torque[k] N m at the joint, sent only while the drive follows the command), then
  /// SYNC. The torques of drives not in operation enabled are sent as zero.
  void beginCycle(const double* torque, std::int64_t now_ns, FrameSink& out);
  /// Every operational drive's TPDO for the last SYNC is in.
  bool cycleComplete() const;
  /// Closes the cycle: missing TPDOs, state-machine timeouts, fault states.
  void endCycle(std::int64_t now_ns);

  const DriveFeedback& feedback(int k) const { return drives_[idx(k)].fb; }
  const DriveReport& report(int k) const { return drives_[idx(k)].rep; }
  /// True when the drive can take torque commands (health ok, operational, TPDOs flowing).
  bool usable(int k) const { return drives_[idx(k)].rep.health == DriveHealth::kOk; }
  bool operational(int k) const { return drives_[idx(k)].operational; }
  BusState busState() const { return bus_.state(); }
  const BusMonitor& bus() const { return bus_; }
  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t unknownFrames() const { return unknown_frames_; }

  /// Pops the next event (fixed ring; events beyond its size are counted lost).
  bool nextEvent(NetworkEvent& e);
  std::uint64_t lostEvents() const { return lost_events_; }

 private:
  struct Step {
    enum Kind : std::uint8_t { kUpload, kDownload, kNmtStart, kWaitRest } kind = kUpload;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;
    std::uint8_t bytes = 0;
    enum Check : std::uint8_t {
      kNone,
      kDeviceType,
      kDeviceName,
      kInitialStatus,
      kErrorCode,
      kRatedTorque,
      kModeDisplay,
    } check = kNone;
    bool optional = false;  ///< an abort skips the step instead of failing the script
  };
  struct Drive {
    DriveConfig cfg;
    SdoClient sdo;
    Cia402Sequencer seq;
    HeartbeatConsumer hb;
    DriveFeedback fb;
    DriveReport rep;
    std::vector<Step> script;
    std::size_t step = 0;
    int attempts = 0;
    bool issued = false;  ///< the current step's SDO transfer was started
    bool script_running = false;
    bool configured = false;   ///< script finished successfully
    bool operational = false;  ///< NMT start sent
    bool emcy_latched = false, hb_latched = false, pdo_latched = false, refused_latched = false;
    bool reboot_latched = false, fault_seen = false;
    bool late_reported = false;  ///< kPdoLate sent; cleared by the next timely TPDO
    int missed = 0;
    std::uint16_t drive_code = 0;  ///< the drive's error code (EMCY / 603Fh)
    PdoMapping tpdo;
    PdoMapping tpdo2;  ///< velocity_pdo
    std::int64_t script_started_ns = 0;
    // kWaitRest: since when, the next poll, which object is read next, whether 606Ch exists
    std::int64_t rest_started_ns = -1, rest_next_ns = 0;
    bool rest_read_velocity = false, rest_no_velocity = false;
  };

  static std::size_t idx(int k) { return static_cast<std::size_t>(k); }
  std::vector<Step> buildScript(const DriveConfig& d) const;
  void startScript(Drive& d, std::int64_t now_ns, FrameSink& out);
  void runScript(Drive& d, std::int64_t now_ns, FrameSink& out);
  bool checkStep(Drive& d, const Step& s);
  /// kWaitRest after a transfer ended: true when the step is done (false: keep waiting).
  bool restStep(Drive& d, SdoResult r, std::int64_t now_ns, int k);
  void failScript(Drive& d, std::uint32_t abort, int k);
  void updateHealth(Drive& d);
  void event(NetworkEvent::Kind kind, int drive, std::uint32_t value);
  void lateTpdo(Drive& d, int k, std::uint32_t echo);
  int driveOfNode(int node) const;

  NetworkConfig cfg_;
  int n_ = 0;
  std::vector<Drive> drives_;
  std::array<int, 128> node_to_drive_{};
  BusMonitor bus_;
  bool bus_latched_ = false;
  bool transport_latched_ = false;
  bool started_ = false;
  bool cycle_open_ = false;      ///< between beginCycle and endCycle
  std::uint8_t sync_count_ = 0;  ///< of the last SYNC sent (sync_counter)
  std::int64_t next_master_heartbeat_ = 0;
  std::uint64_t cycles_ = 0, unknown_frames_ = 0, lost_events_ = 0;
  std::array<NetworkEvent, 64> events_{};
  std::size_t ev_head_ = 0, ev_size_ = 0;
};

}  // namespace pkm::canopen
