#include "pkm/canopen/drive_node.hpp"

#include <algorithm>
#include <cmath>

#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/sdo_protocol.hpp"

namespace pkm::canopen {

namespace {
constexpr std::uint64_t u(std::int64_t v, int bytes) {
  return static_cast<std::uint64_t>(v) & (bytes >= 8 ? ~0ULL : (1ULL << (8 * bytes)) - 1);
}
constexpr std::uint16_t kStatusFollowsCommand = 0x1000;  // CST: bit 12, drive follows the command

std::uint8_t errorRegisterFor(std::uint16_t code) {
  std::uint8_t r = error_register::kGeneric;
  switch (code >> 12) {
    case 0x2:
      r |= error_register::kCurrent;
      break;
    case 0x3:
      r |= error_register::kVoltage;
      break;
    case 0x4:
      r |= error_register::kTemperature;
      break;
    case 0x8:
      r |= error_register::kCommunication;
      break;
    case 0xF:
      r |= error_register::kManufacturer;
      break;
    default:
      break;
  }
  return r;
}
}  // namespace

void Cia402DriveNode::addPdo(bool receive, int n, std::uint32_t cob_id, std::uint8_t type,
                             std::initializer_list<std::uint32_t> mapping) {
  const auto comm =
      static_cast<std::uint16_t>((receive ? kRpdoCommunication : kTpdoCommunication) + n - 1);
  const auto map = static_cast<std::uint16_t>((receive ? kRpdoMapping : kTpdoMapping) + n - 1);
  od_.add(comm, 0, DataType::kUnsigned8, Access::kConst, 2);
  od_.add(comm, 1, DataType::kUnsigned32, Access::kRw, cob_id).check =
      [this, comm](std::uint64_t v) { return checkCobId(comm, v); };
  od_.add(comm, 2, DataType::kUnsigned8, Access::kRw, type).check = [](std::uint64_t v) {
    // synchronous (0: acyclic, 1..240: every n-th SYNC); event-driven types are not emulated
    return v <= 240 ? 0U : sdo_abort::kInvalidValue;
  };
  od_.add(map, 0, DataType::kUnsigned8, Access::kRw, mapping.size()).check =
      [this, map](std::uint64_t v) { return checkMappingCount(map, v); };
  std::uint8_t sub = 1;
  for (std::uint32_t e : mapping) {
    od_.add(map, sub, DataType::kUnsigned32, Access::kRw, e).check =
        [this, map, sub](std::uint64_t v) { return checkMappingEntry(map, sub, v); };
    ++sub;
  }
  for (; sub <= kMaxMappedObjects; ++sub) {
    od_.add(map, sub, DataType::kUnsigned32, Access::kRw, 0).check =
        [this, map, sub](std::uint64_t v) { return checkMappingEntry(map, sub, v); };
  }
}

void Cia402DriveNode::buildDictionary() {
  const int node = opt_.node_id;
  od_.add(od::kDeviceType, 0, DataType::kUnsigned32, Access::kConst, kDeviceTypeServoDrive);
  od_.add(od::kErrorRegister, 0, DataType::kUnsigned8, Access::kRo, 0, true);
  od_.add(od::kCommunicationCyclePeriod, 0, DataType::kUnsigned32, Access::kRw, 0);
  // 1019h: 0 SYNC without data, 2..240 SYNC with a counter (1 is reserved, CiA 301).
  od_.add(od::kSyncCounterOverflow, 0, DataType::kUnsigned8, Access::kRw, 0).check =
      [](std::uint64_t v) {
        return v == 0 || (v >= 2 && v <= 240) ? 0U : sdo_abort::kInvalidValue;
      };
  od_.addString(od::kDeviceName, 0, opt_.name);
  od_.add(od::kConsumerHeartbeatTime, 0, DataType::kUnsigned8, Access::kConst, 1);
  od_.add(od::kConsumerHeartbeatTime, 1, DataType::kUnsigned32, Access::kRw, 0).check =
      [this](std::uint64_t v) {
        const int master = static_cast<int>((v >> 16) & 0xFFU);
        if (master > 127) return sdo_abort::kInvalidValue;
        master_hb_.stop();
        master_hb_.configure(static_cast<std::int64_t>(v & 0xFFFFU) * 1'000'000);
        return 0U;
      };
  od_.add(od::kProducerHeartbeatTime, 0, DataType::kUnsigned16, Access::kRw, 0).check =
      [this](std::uint64_t) {
        next_heartbeat_ = now_ns_;
        return 0U;
      };
  od_.add(od::kIdentity, 0, DataType::kUnsigned8, Access::kConst, 4);
  od_.add(od::kIdentity, 1, DataType::kUnsigned32, Access::kConst, 0x504B4D00);  // "PKM"
  od_.add(od::kIdentity, 2, DataType::kUnsigned32, Access::kConst, 0x00000402);
  od_.add(od::kIdentity, 3, DataType::kUnsigned32, Access::kConst, 0x00010000);
  od_.add(od::kIdentity, 4, DataType::kUnsigned32, Access::kConst,
          static_cast<std::uint32_t>(node));
  addPdo(true, 1, rpdoCobId(1, node), 1, {0x60400010});
  addPdo(true, 2, kPdoInvalid | rpdoCobId(2, node), 1, {});
  addPdo(true, 3, kPdoInvalid | rpdoCobId(3, node), 1, {});
  addPdo(true, 4, kPdoInvalid | rpdoCobId(4, node), 1, {});
  addPdo(false, 1, kPdoNoRtr | tpdoCobId(1, node), 1, {0x60410010});
  addPdo(false, 2, kPdoNoRtr | tpdoCobId(2, node), 1, {0x60410010, 0x60640020});
  addPdo(false, 3, kPdoInvalid | kPdoNoRtr | tpdoCobId(3, node), 1, {});
  addPdo(false, 4, kPdoInvalid | kPdoNoRtr | tpdoCobId(4, node), 1, {});
  od_.add(od::kAbortConnectionOption, 0, DataType::kInteger16, Access::kRw, 1).check =
      [](std::uint64_t v) {
        const auto c = static_cast<std::int16_t>(v);
        return c >= 0 && c <= 3 ? 0U : sdo_abort::kInvalidValue;
      };
  od_.add(od::kErrorCode, 0, DataType::kUnsigned16, Access::kRo, 0, true);
  od_.add(od::kControlword, 0, DataType::kUnsigned16, Access::kRw, 0, true).check =
      [this](std::uint64_t v) {
        applyControlword(static_cast<std::uint16_t>(v), now_ns_, *sink_);
        return 0U;
      };
  od_.add(od::kStatusword, 0, DataType::kUnsigned16, Access::kRo, 0, true);
  od_.add(od::kQuickStopOption, 0, DataType::kInteger16, Access::kRw, 2).check =
      [this](std::uint64_t v) {
        const auto c = static_cast<std::int16_t>(v);
        if (c < 0 || c > 8 || c == 3 || c == 4 || c == 7 || c == 8) return sdo_abort::kInvalidValue;
        fsm_.setQuickStopOption(c);
        return 0U;
      };
  od_.add(od::kFaultReactionOption, 0, DataType::kInteger16, Access::kRw, 2);
  od_.add(od::kModesOfOperation, 0, DataType::kInteger8, Access::kRw, 0, true).check =
      [this](std::uint64_t v) {
        const auto m = static_cast<std::int8_t>(v);
        if (m != 0 && m != kModeCyclicSynchronousTorque) return sdo_abort::kInvalidValue;
        od_.set(od::kModesOfOperationDisplay, 0, u(m, 1));
        return 0U;
      };
  od_.add(od::kModesOfOperationDisplay, 0, DataType::kInteger8, Access::kRo, 0, true);
  od_.add(od::kPositionActual, 0, DataType::kInteger32, Access::kRo, 0, true);
  od_.add(od::kVelocityActual, 0, DataType::kInteger32, Access::kRo, 0, true);
  od_.add(od::kTargetTorque, 0, DataType::kInteger16, Access::kRw, 0, true);
  od_.add(od::kMaxTorque, 0, DataType::kUnsigned16, Access::kRw, 3000, true);
  od_.add(od::kMotorRatedTorque, 0, DataType::kUnsigned32, Access::kRo,
          static_cast<std::uint64_t>(std::llround(opt_.rated_torque * 1000.0)));
  od_.add(od::kTorqueActual, 0, DataType::kInteger16, Access::kRo, 0, true);
  od_.add(od::kSupportedDriveModes, 0, DataType::kUnsigned32, Access::kRo,
          0x00000200);                   // bit 9: cst
  od_.addWritableString(0x2000, 0, 64);  // manufacturer area: a user label (segmented SDO)
}

void Cia402DriveNode::configure(const DriveNodeOptions& options) {
  opt_ = options;
  od_ = ObjectDictionary{};
  buildDictionary();
  defaults_ = od_;
  sdo_.setNode(opt_.node_id);
  configured_ = true;
}

void Cia402DriveNode::restoreCommunicationDefaults() {
  for (const OdEntry& e : defaults_.entries()) {
    if (e.index >= 0x1000 && e.index <= 0x1FFF) od_.set(e.index, e.sub, e.value);
  }
  master_hb_.stop();
  master_hb_.configure(0);
  rpdo_pending_.fill(false);
}

void Cia402DriveNode::powerOn(std::int64_t now_ns, FrameSink& out) {
  now_ns_ = now_ns;
  for (const OdEntry& e : defaults_.entries()) od_.set(e.index, e.sub, e.value);
  fsm_ = Cia402Device{};
  fsm_.powerUp();
  restoreCommunicationDefaults();
  syncs_ = 0;
  fault_reaction_pending_ = false;
  nmt_ = NmtState::kBootUp;
  send(encodeHeartbeat(opt_.node_id, NmtState::kBootUp), out);  // boot-up message
  nmt_ = NmtState::kPreOperational;
  od_.set(od::kStatusword, 0, fsm_.statusword());
}

void Cia402DriveNode::send(const Frame& f, FrameSink& out) {
  if (!silent_) out.push(f);
}

std::uint32_t Cia402DriveNode::checkCobId(std::uint16_t comm, std::uint64_t v) const {
  if ((v & 0x20000000U) != 0) return sdo_abort::kInvalidValue;  // 29-bit PDOs not supported
  const std::uint64_t old = od_.raw(comm, 1);
  const bool old_valid = (old & kPdoInvalid) == 0, new_valid = (v & kPdoInvalid) == 0;
  if (old_valid && new_valid && (old & 0x7FFU) != (v & 0x7FFU)) return sdo_abort::kInvalidValue;
  if ((v & 0x7FFU) == 0) return sdo_abort::kInvalidValue;
  return 0;
}

bool Cia402DriveNode::pdoMapping(std::uint16_t map, PdoMapping& m) const {
  m = PdoMapping{};
  const auto count = static_cast<int>(od_.raw(map, 0));
  for (int i = 1; i <= count && i <= kMaxMappedObjects; ++i) {
    const PdoMapEntry e =
        decodeMapEntry(static_cast<std::uint32_t>(od_.raw(map, static_cast<std::uint8_t>(i))));
    m.add(e.index, e.sub, e.bits);
  }
  return m.valid();
}

std::uint32_t Cia402DriveNode::checkMappingEntry(std::uint16_t map, std::uint8_t sub,
                                                 std::uint64_t v) const {
  (void)sub;
  const auto comm = static_cast<std::uint16_t>(map - 0x200);
  if ((od_.raw(comm, 1) & kPdoInvalid) == 0 || od_.raw(map, 0) != 0) return sdo_abort::kDeviceState;
  if (v == 0) return 0;  // clearing an entry
  const PdoMapEntry e = decodeMapEntry(static_cast<std::uint32_t>(v));
  const OdEntry* o = od_.find(e.index, e.sub);
  if (o == nullptr || !o->pdo_mappable || sizeOf(o->type) * 8 != e.bits)
    return sdo_abort::kNotMappable;
  const bool receive = map < kTpdoMapping;
  if (receive && o->access != Access::kRw && o->access != Access::kWo)
    return sdo_abort::kNotMappable;
  return 0;
}

std::uint32_t Cia402DriveNode::checkMappingCount(std::uint16_t map, std::uint64_t count) const {
  const auto comm = static_cast<std::uint16_t>(map - 0x200);
  if ((od_.raw(comm, 1) & kPdoInvalid) == 0) return sdo_abort::kDeviceState;
  if (count > kMaxMappedObjects) return sdo_abort::kValueTooHigh;
  int bits = 0;
  for (std::uint64_t i = 1; i <= count; ++i) {
    const PdoMapEntry e =
        decodeMapEntry(static_cast<std::uint32_t>(od_.raw(map, static_cast<std::uint8_t>(i))));
    const OdEntry* o = od_.find(e.index, e.sub);
    if (o == nullptr || !o->pdo_mappable || sizeOf(o->type) * 8 != e.bits)
      return sdo_abort::kNotMappable;
    bits += e.bits;
  }
  if (bits > 64) return sdo_abort::kPdoLength;
  return 0;
}

void Cia402DriveNode::afterTransition(int t, std::int64_t now_ns, FrameSink& out) {
  (void)now_ns;
  if (t == 15) {  // fault reset: the error is gone
    od_.set(od::kErrorCode, 0, 0);
    od_.set(od::kErrorRegister, 0, 0);
    Emergency e;
    send(encodeEmcy(opt_.node_id, e), out);
  }
  std::uint16_t sw = fsm_.statusword();
  if (followsCommand()) sw |= kStatusFollowsCommand;
  od_.set(od::kStatusword, 0, sw);
}

void Cia402DriveNode::applyControlword(std::uint16_t cw, std::int64_t now_ns, FrameSink& out) {
  const int t = fsm_.applyControlword(cw);
  afterTransition(t, now_ns, out);
}

void Cia402DriveNode::faultNow(std::uint16_t code, std::uint8_t reg, std::int64_t now_ns,
                               FrameSink& out) {
  if (fsm_.fault(code) == 0) return;
  od_.set(od::kErrorCode, 0, code);
  od_.set(od::kErrorRegister, 0, reg);
  Emergency e;
  e.code = code;
  e.error_register = reg;
  send(encodeEmcy(opt_.node_id, e), out);
  fault_reaction_pending_ = true;
  afterTransition(13, now_ns, out);
}

void Cia402DriveNode::leaveOperational(std::int64_t now_ns, FrameSink& out) {
  if (!fsm_.powerStageOn()) return;
  // CiA 402 6007h abort connection option: 1 fault, 2 disable voltage, 3 quick stop.
  switch (od_.signedValue(od::kAbortConnectionOption, 0)) {
    case 1:
      faultNow(0x8100, errorRegisterFor(0x8100), now_ns, out);
      break;
    case 2:
      applyControlword(controlword::kDisableVoltage, now_ns, out);
      break;
    case 3:
      applyControlword(controlword::kQuickStop, now_ns, out);
      break;
    default:
      break;
  }
}

void Cia402DriveNode::onFrame(const Frame& f, std::int64_t now_ns, FrameSink& out) {
  if (silent_ || f.error() || f.remote() || f.extended()) return;
  now_ns_ = now_ns;
  sink_ = &out;
  const std::uint32_t id = f.cobId();
  if (id == kNmtCobId) {
    NmtCommand c{};
    int node = 0;
    if (decodeNmt(f, c, node) != DecodeStatus::kOk || (node != 0 && node != opt_.node_id)) return;
    switch (c) {
      case NmtCommand::kStart:
        // Watching the master starts now (not only at its first heartbeat, as CiA 301 has it):
        // an operational drive that never hears its master stops after the consumer time.
        if (nmt_ != NmtState::kOperational &&
            (od_.raw(od::kConsumerHeartbeatTime, 1) & 0xFFFFU) != 0) {
          master_hb_.start(now_ns);
        }
        nmt_ = NmtState::kOperational;
        break;
      case NmtCommand::kStop:
        if (nmt_ == NmtState::kOperational) leaveOperational(now_ns, out);
        nmt_ = NmtState::kStopped;
        break;
      case NmtCommand::kEnterPreOperational:
        if (nmt_ == NmtState::kOperational) leaveOperational(now_ns, out);
        nmt_ = NmtState::kPreOperational;
        break;
      case NmtCommand::kResetNode:
        powerOn(now_ns, out);
        break;
      case NmtCommand::kResetCommunication:
        restoreCommunicationDefaults();
        nmt_ = NmtState::kBootUp;
        send(encodeHeartbeat(opt_.node_id, NmtState::kBootUp), out);
        nmt_ = NmtState::kPreOperational;
        break;
    }
    return;
  }
  if (nmt_ == NmtState::kStopped) return;  // only NMT is served when stopped
  if (id == sdoRxCobId(opt_.node_id)) {
    Frame r;
    if (sdo_.onRequest(f, now_ns, r)) send(r, out);
    return;
  }
  const std::uint64_t consumer = od_.raw(od::kConsumerHeartbeatTime, 1);
  const int master = static_cast<int>((consumer >> 16) & 0xFFU);
  if ((consumer & 0xFFFFU) != 0 && id == heartbeatCobId(master)) {
    int node = 0;
    NmtState st{};
    if (decodeHeartbeat(f, node, st) == DecodeStatus::kOk) master_hb_.onHeartbeat(st, now_ns);
    return;
  }
  for (int i = 0; i < 4; ++i) {
    const std::uint64_t cob = od_.raw(static_cast<std::uint16_t>(kRpdoCommunication + i), 1);
    if ((cob & kPdoInvalid) != 0 || (cob & 0x7FFU) != id) continue;
    if (nmt_ != NmtState::kOperational) return;
    PdoMapping m;
    if (!pdoMapping(static_cast<std::uint16_t>(kRpdoMapping + i), m) || f.len != m.bytes()) {
      ++pdo_errors_;
      sendEmcy(emcy_code::kPdoLength, out);  // CiA 301: PDO not processed due to length error
      return;
    }
    rpdo_latch_[static_cast<std::size_t>(i)] = f;
    rpdo_pending_[static_cast<std::size_t>(i)] = true;
    return;
  }
}

void Cia402DriveNode::sync(std::int64_t now_ns, FrameSink& out, std::uint8_t counter) {
  if (silent_ || nmt_ != NmtState::kOperational) return;
  sync_counter_ = counter;
  now_ns_ = now_ns;
  sink_ = &out;
  ++syncs_;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!rpdo_pending_[i]) continue;
    rpdo_pending_[i] = false;
    PdoMapping m;
    if (!pdoMapping(static_cast<std::uint16_t>(kRpdoMapping + i), m)) continue;
    std::array<std::uint32_t, kMaxMappedObjects> v{};
    if (unpackPdo(m, rpdo_latch_[i], v.data()) != DecodeStatus::kOk) continue;
    for (int e = 0; e < m.count; ++e) {
      const PdoMapEntry& me = m.entries[static_cast<std::size_t>(e)];
      std::uint8_t bytes[4];
      putU32(bytes, v[static_cast<std::size_t>(e)]);
      od_.write(me.index, me.sub, bytes, me.bits / 8U);  // runs the entry's checks (controlword)
    }
  }
  if (fsm_.state() == Cia402State::kFaultReactionActive)
    afterTransition(fsm_.faultReactionDone(), now_ns, out);
  afterTransition(0, now_ns, out);
}

void Cia402DriveNode::sendTpdos(FrameSink& out) {
  if (silent_ || nmt_ != NmtState::kOperational) return;
  for (int i = 0; i < 4; ++i) {
    const auto comm = static_cast<std::uint16_t>(kTpdoCommunication + i);
    const std::uint64_t cob = od_.raw(comm, 1);
    if ((cob & kPdoInvalid) != 0) continue;
    std::uint64_t type = od_.raw(comm, 2);
    if (type == 0) type = 1;
    if (syncs_ % type != 0) continue;
    PdoMapping m;
    if (!pdoMapping(static_cast<std::uint16_t>(kTpdoMapping + i), m)) continue;
    std::array<std::uint32_t, kMaxMappedObjects> v{};
    for (int e = 0; e < m.count; ++e) {
      const PdoMapEntry& me = m.entries[static_cast<std::size_t>(e)];
      v[static_cast<std::size_t>(e)] = static_cast<std::uint32_t>(od_.raw(me.index, me.sub));
      // With a SYNC counter (1019h), statusword bits 14-15 (manufacturer-specific) echo its two
      // low bits: the master matches each TPDO to its SYNC (drive_network.hpp).
      if (me.index == od::kStatusword && od_.raw(od::kSyncCounterOverflow, 0) > 0) {
        v[static_cast<std::size_t>(e)] = (v[static_cast<std::size_t>(e)] & 0x3FFFU) |
                                         ((static_cast<std::uint32_t>(sync_counter_) & 3U) << 14);
      }
    }
    Frame f;
    f.id = static_cast<std::uint32_t>(cob & 0x7FFU);
    packPdo(m, v.data(), f);
    send(f, out);
  }
}

void Cia402DriveNode::poll(std::int64_t now_ns, FrameSink& out) {
  // A silent node (cut cable) still runs: it notices the master is gone and stops by itself.
  now_ns_ = now_ns;
  sink_ = &out;
  if (fsm_.state() == Cia402State::kFaultReactionActive)
    afterTransition(fsm_.faultReactionDone(), now_ns, out);
  const std::uint64_t period_ms = od_.raw(od::kProducerHeartbeatTime, 0);
  if (period_ms > 0 && now_ns >= next_heartbeat_) {
    if (!heartbeat_muted_) send(encodeHeartbeat(opt_.node_id, nmt_), out);
    next_heartbeat_ = now_ns + static_cast<std::int64_t>(period_ms) * 1'000'000;
  }
  if (master_hb_.poll(now_ns) == HeartbeatEvent::kTimeout) {
    // The master went silent (CiA 301 heartbeat error): EMCY, and the drive reacts as its
    // 6007h abort connection option says (1 fault, 2 disable voltage, 3 quick stop, 0 none).
    const auto option = od_.signedValue(od::kAbortConnectionOption, 0);
    if (fsm_.powerStageOn() && option == 1) {
      faultNow(emcy_code::kHeartbeatError, errorRegisterFor(emcy_code::kHeartbeatError), now_ns,
               out);
    } else {
      sendEmcy(emcy_code::kHeartbeatError, out);
      if (fsm_.powerStageOn() && option == 2)
        applyControlword(controlword::kDisableVoltage, now_ns, out);
      if (fsm_.powerStageOn() && option == 3)
        applyControlword(controlword::kQuickStop, now_ns, out);
    }
  }
  Frame abort;
  if (sdo_.poll(now_ns, abort)) send(abort, out);
}

void Cia402DriveNode::setActual(std::int32_t position, std::int32_t velocity, std::int16_t torque) {
  od_.setSigned(od::kPositionActual, 0, position);
  od_.setSigned(od::kVelocityActual, 0, velocity);
  od_.setSigned(od::kTorqueActual, 0, torque);
}

std::int16_t Cia402DriveNode::maxTorque() const {
  return static_cast<std::int16_t>(std::min<std::uint64_t>(od_.raw(od::kMaxTorque, 0), 32767));
}

std::int16_t Cia402DriveNode::commandedTorque() const {
  const std::int64_t t = od_.signedValue(od::kTargetTorque, 0);
  const std::int64_t m = maxTorque();
  return static_cast<std::int16_t>(std::clamp<std::int64_t>(t, -m, m));
}

void Cia402DriveNode::quickStopDone(std::int64_t now_ns, FrameSink& out) {
  afterTransition(fsm_.quickStopDone(), now_ns, out);
}

void Cia402DriveNode::injectFault(std::uint16_t code, std::int64_t now_ns, FrameSink& out) {
  faultNow(code, errorRegisterFor(code), now_ns, out);
}

void Cia402DriveNode::sendEmcy(std::uint16_t code, FrameSink& out) {
  Emergency e;
  e.code = code;
  e.error_register = errorRegisterFor(code);
  send(encodeEmcy(opt_.node_id, e), out);
}

}  // namespace pkm::canopen
