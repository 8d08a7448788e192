#include "pkm/canopen/drive_network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "pkm/canopen/bus_load.hpp"
#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/nmt.hpp"

namespace pkm::canopen {

const char* toString(DriveHealth h) {
  switch (h) {
    case DriveHealth::kOk:
      return "ok";
    case DriveHealth::kBooting:
      return "starting up";
    case DriveHealth::kBusOff:
      return "CAN bus-off";
    case DriveHealth::kConfigFailed:
      return "start-up failed";
    case DriveHealth::kRebooted:
      return "drive rebooted (configuration lost)";
    case DriveHealth::kHeartbeatLost:
      return "heartbeat lost";
    case DriveHealth::kPdoMissing:
      return "no process data (TPDO)";
    case DriveHealth::kFault:
      return "drive fault";
    case DriveHealth::kRefused:
      return "state machine timeout (drive refuses the command)";
  }
  return "unknown";
}

namespace {
constexpr std::uint32_t faultCode(FaultSource s, std::uint16_t code) {
  return (static_cast<std::uint32_t>(s) << 16) | code;
}
// The cyclic mapping (see the header).
constexpr PdoMapEntry kRpdoEntries[] = {{od::kControlword, 0, 16}, {od::kTargetTorque, 0, 16}};
constexpr PdoMapEntry kTpdoEntries[] = {
    {od::kStatusword, 0, 16}, {od::kPositionActual, 0, 32}, {od::kTorqueActual, 0, 16}};
constexpr PdoMapEntry kTpdo2Entries[] = {{od::kVelocityActual, 0, 32}};  // velocity_pdo
}  // namespace

BusLoadBudget busLoadBudget(const NetworkConfig& cfg, double bitrate) {
  BusLoadBudget b;
  const int n = static_cast<int>(cfg.drives.size());
  const int rpdo_bytes = 4, tpdo_bytes = 8, tpdo2_bytes = 4;  // kRpdoEntries, kTpdo(2)Entries
  b.frames_per_cycle = 1 + (cfg.velocity_pdo ? 3 : 2) * n;
  b.bits_per_cycle = worstCaseFrameBits(cfg.sync_counter > 0 ? 1 : 0) +
                     n * (worstCaseFrameBits(rpdo_bytes) + worstCaseFrameBits(tpdo_bytes) +
                          (cfg.velocity_pdo ? worstCaseFrameBits(tpdo2_bytes) : 0));
  const double period_s = static_cast<double>(cfg.period_ns) * 1e-9;
  b.cyclic_load = b.bits_per_cycle / (bitrate * period_s);
  const int hb = worstCaseFrameBits(1);
  if (cfg.heartbeat_period_ms > 0)
    b.heartbeat_bits_per_s += n * hb * 1000.0 / cfg.heartbeat_period_ms;
  if (cfg.master_heartbeat_period_ms > 0)
    b.heartbeat_bits_per_s += hb * 1000.0 / cfg.master_heartbeat_period_ms;
  b.total_load = b.cyclic_load + b.heartbeat_bits_per_s / bitrate;
  b.worst_completion_bits = b.bits_per_cycle + hb;
  b.all_in_one_cycle_bits = b.bits_per_cycle + (n + 1) * hb;
  return b;
}

double maxCycleRate(const NetworkConfig& cfg, double bitrate) {
  return bitrate / busLoadBudget(cfg, bitrate).worst_completion_bits;
}

void requireCyclicFit(const NetworkConfig& cfg, double bitrate) {
  const BusLoadBudget b = busLoadBudget(cfg, bitrate);
  const double period_bits = bitrate * static_cast<double>(cfg.period_ns) * 1e-9;
  if (b.worst_completion_bits <= period_bits) return;
  char line[400];
  std::snprintf(
      line, sizeof line,
      "drives_can: %zu drives at %.0f Hz need up to %d bits per cycle (SYNC, %d PDOs, one "
      "heartbeat ahead of them: %.1f%% of %.0f bit/s x %.3g ms), more than one period "
      "allows; at most %.0f Hz on this bus, or fewer drives per bus",
      cfg.drives.size(), 1e9 / static_cast<double>(cfg.period_ns), b.worst_completion_bits,
      b.frames_per_cycle - 1, 100.0 * b.worst_completion_bits / period_bits, bitrate,
      static_cast<double>(cfg.period_ns) * 1e-6, std::floor(maxCycleRate(cfg, bitrate)));
  throw std::invalid_argument(line);
}

void DriveNetwork::configure(const NetworkConfig& cfg) {
  if (cfg.drives.empty()) throw std::invalid_argument("CAN network: no drives");
  if (static_cast<int>(cfg.drives.size()) > kMaxDrives)
    throw std::invalid_argument("CAN network: too many drives");
  if (!validNodeId(cfg.master_node_id))
    throw std::invalid_argument("CAN network: master node id must be 1..127");
  if (cfg.period_ns <= 0) throw std::invalid_argument("CAN network: period must be positive");
  // The echo is the counter's two low bits: N then 1 would echo the same for N = 1 mod 4.
  if (cfg.sync_counter != 0 &&
      (cfg.sync_counter < 2 || cfg.sync_counter > 240 || cfg.sync_counter % 4 == 1))
    throw std::invalid_argument(
        "CAN network: sync_counter must be 0 or 2..240 (1019h), and not 1 modulo 4");
  node_to_drive_.fill(-1);
  for (std::size_t k = 0; k < cfg.drives.size(); ++k) {
    const DriveConfig& d = cfg.drives[k];
    const std::string who = "CAN drive " + (d.name.empty() ? std::to_string(k + 1) : d.name);
    if (!validNodeId(d.node_id)) throw std::invalid_argument(who + ": node id must be 1..127");
    if (d.node_id == cfg.master_node_id)
      throw std::invalid_argument(who + ": node id is the master's");
    if (node_to_drive_[static_cast<std::size_t>(d.node_id)] >= 0) {
      throw std::invalid_argument(who + ": node id " + std::to_string(d.node_id) + " used twice");
    }
    node_to_drive_[static_cast<std::size_t>(d.node_id)] = static_cast<int>(k);
    const DriveScaling& s = d.scaling;
    if (s.encoder_counts <= 0 || !(s.gear_ratio > 0.0) || (s.direction != 1 && s.direction != -1) ||
        !(s.rated_torque > 0.0) || !std::isfinite(s.zero)) {
      throw std::invalid_argument(
          who + ": bad scaling (counts > 0, gear > 0, direction +-1, rated torque > 0)");
    }
    if (!(d.torque_limit > 0.0))
      throw std::invalid_argument(who + ": torque limit must be positive");
  }
  cfg_ = cfg;
  n_ = static_cast<int>(cfg.drives.size());
  drives_.clear();
  drives_.resize(cfg.drives.size());
  for (std::size_t k = 0; k < cfg.drives.size(); ++k) {
    Drive& d = drives_[k];
    d.cfg = cfg.drives[k];
    d.sdo.setNode(d.cfg.node_id);
    d.sdo.setTimeout(cfg.sdo_timeout_ns);
    d.seq.setTimeout(cfg.transition_timeout_ns);
    d.hb.configure(cfg.heartbeat_timeout_ns);
    d.script = buildScript(d.cfg);
    for (const PdoMapEntry& e : kTpdoEntries) d.tpdo.add(e.index, e.sub, e.bits);
    for (const PdoMapEntry& e : kTpdo2Entries) d.tpdo2.add(e.index, e.sub, e.bits);
  }
  started_ = false;
}

std::vector<DriveNetwork::Step> DriveNetwork::buildScript(const DriveConfig& d) const {
  std::vector<Step> s;
  auto up = [&](std::uint16_t index, std::uint8_t sub, Step::Check check, bool optional = false) {
    Step st;
    st.kind = Step::kUpload;
    st.index = index;
    st.sub = sub;
    st.check = check;
    st.optional = optional;
    s.push_back(st);
  };
  auto down = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t bytes) {
    Step st;
    st.kind = Step::kDownload;
    st.index = index;
    st.sub = sub;
    st.value = value;
    st.bytes = bytes;
    s.push_back(st);
  };
  const int node = d.node_id;
  up(od::kDeviceType, 0, Step::kDeviceType);
  up(od::kDeviceName, 0, Step::kDeviceName, true);
  up(od::kStatusword, 0, Step::kInitialStatus);
  up(od::kErrorCode, 0, Step::kErrorCode, true);
  // Whatever state it is in: stop (T11 from operation enabled), then power off (T12 / T7 / T9 /
  // T10) -> switch on disabled. A drive in fault stays in fault (reported) unless asked.
  down(od::kControlword, 0, controlword::kQuickStop, 2);
  Step rest;  // a moving axis: its quick stop ramp runs to rest before the power goes off
  rest.kind = Step::kWaitRest;
  rest.index = od::kVelocityActual;
  s.push_back(rest);
  down(od::kControlword, 0, controlword::kDisableVoltage, 2);
  if (cfg_.reset_faults_at_startup) {
    down(od::kControlword, 0, controlword::kFaultReset, 2);
    down(od::kControlword, 0, controlword::kDisableVoltage, 2);
  }
  down(od::kModesOfOperation, 0, static_cast<std::uint8_t>(kModeCyclicSynchronousTorque), 1);
  down(od::kQuickStopOption, 0, static_cast<std::uint16_t>(cfg_.quick_stop_option), 2);
  // 6007h = 1: a drive that loses the gateway (its 1016h consumer times out, or NMT takes it out
  // of operational) goes to fault by itself and stays there until a reset. Its default is
  // often 0, no action: a hung gateway would leave the last torque applied.
  down(od::kAbortConnectionOption, 0, 1, 2);
  up(od::kMotorRatedTorque, 0, Step::kRatedTorque);
  const double max_pm =
      std::nearbyint(1000.0 * d.torque_limit / (d.scaling.gear_ratio * d.scaling.rated_torque));
  down(od::kMaxTorque, 0, static_cast<std::uint16_t>(std::clamp(max_pm, 1.0, 32767.0)), 2);
  down(od::kTargetTorque, 0, 0, 2);
  // 1019h before 1006h (CiA 301 lets a SYNC producer change it only while 1006h is 0). 0 is
  // written too, so that a counter left by another master goes; a drive without 1019h skips it.
  down(od::kSyncCounterOverflow, 0, static_cast<std::uint8_t>(cfg_.sync_counter), 1);
  s.back().optional = cfg_.sync_counter == 0;
  down(od::kCommunicationCyclePeriod, 0, static_cast<std::uint32_t>(cfg_.period_ns / 1000), 4);
  down(od::kProducerHeartbeatTime, 0, static_cast<std::uint16_t>(cfg_.heartbeat_period_ms), 2);
  down(od::kConsumerHeartbeatTime, 1,
       (static_cast<std::uint32_t>(cfg_.master_node_id) << 16) |
           static_cast<std::uint16_t>(cfg_.master_heartbeat_timeout_ms),
       4);
  // PDOs: disable every one, map RPDO1 and TPDO1, enable those two (CiA 301 7.5.2.35-38).
  for (int i = 0; i < 4; ++i) {
    down(static_cast<std::uint16_t>(kRpdoCommunication + i), 1,
         kPdoInvalid | rpdoCobId(i + 1, node), 4);
  }
  down(kRpdoMapping, 0, 0, 1);
  std::uint8_t sub = 1;
  for (const PdoMapEntry& e : kRpdoEntries) down(kRpdoMapping, sub++, encodeMapEntry(e), 4);
  down(kRpdoMapping, 0, std::size(kRpdoEntries), 1);
  down(kRpdoCommunication, 2, 1, 1);  // synchronous: actuated at the next SYNC
  down(kRpdoCommunication, 1, rpdoCobId(1, node), 4);
  for (int i = 0; i < 4; ++i) {
    down(static_cast<std::uint16_t>(kTpdoCommunication + i), 1,
         kPdoInvalid | kPdoNoRtr | tpdoCobId(i + 1, node), 4);
  }
  down(kTpdoMapping, 0, 0, 1);
  sub = 1;
  for (const PdoMapEntry& e : kTpdoEntries) down(kTpdoMapping, sub++, encodeMapEntry(e), 4);
  down(kTpdoMapping, 0, std::size(kTpdoEntries), 1);
  down(kTpdoCommunication, 2, 1, 1);  // cyclic synchronous, every SYNC
  down(kTpdoCommunication, 1, kPdoNoRtr | tpdoCobId(1, node), 4);
  if (cfg_.velocity_pdo) {
    const auto map2 = static_cast<std::uint16_t>(kTpdoMapping + 1);
    const auto comm2 = static_cast<std::uint16_t>(kTpdoCommunication + 1);
    down(map2, 0, 0, 1);
    sub = 1;
    for (const PdoMapEntry& e : kTpdo2Entries) down(map2, sub++, encodeMapEntry(e), 4);
    down(map2, 0, std::size(kTpdo2Entries), 1);
    down(comm2, 2, 1, 1);
    down(comm2, 1, kPdoNoRtr | tpdoCobId(2, node), 4);
  }
  up(od::kModesOfOperationDisplay, 0, Step::kModeDisplay);
  Step start;
  start.kind = Step::kNmtStart;
  s.push_back(start);
  return s;
}

void DriveNetwork::event(NetworkEvent::Kind kind, int drive, std::uint32_t value) {
  if (ev_size_ == events_.size()) {
    ++lost_events_;
    return;
  }
  events_[(ev_head_ + ev_size_) % events_.size()] = {kind, drive, value};
  ++ev_size_;
}

void DriveNetwork::lateTpdo(Drive& d, int k, std::uint32_t echo) {
  ++d.rep.late_pdos;
  if (!d.late_reported) event(NetworkEvent::kPdoLate, k, echo);
  d.late_reported = true;
}

bool DriveNetwork::nextEvent(NetworkEvent& e) {
  if (ev_size_ == 0) return false;
  e = events_[ev_head_];
  ev_head_ = (ev_head_ + 1) % events_.size();
  --ev_size_;
  return true;
}

int DriveNetwork::driveOfNode(int node) const {
  if (node < 0 || node > 127) return -1;
  return node_to_drive_[static_cast<std::size_t>(node)];
}

void DriveNetwork::start(std::int64_t now_ns, FrameSink& out) {
  started_ = true;
  out.push(encodeNmt(NmtCommand::kEnterPreOperational, 0));
  next_master_heartbeat_ = now_ns;
  for (Drive& d : drives_) startScript(d, now_ns, out);
  poll(now_ns, out);
}

bool DriveNetwork::booted() const {
  return std::none_of(drives_.begin(), drives_.end(),
                      [](const Drive& d) { return d.script_running; });
}

void DriveNetwork::startScript(Drive& d, std::int64_t now_ns, FrameSink& out) {
  (void)out;
  d.sdo.reset();
  d.step = 0;
  d.attempts = 0;
  d.issued = false;
  d.script_running = true;
  d.configured = false;
  d.operational = false;
  d.script_started_ns = now_ns;
  d.rest_started_ns = -1;
  d.hb.stop();
  d.fb = DriveFeedback{};
  d.missed = 0;
  d.rep.sdo_abort = 0;
  d.rep.health = DriveHealth::kBooting;
}

void DriveNetwork::failScript(Drive& d, std::uint32_t abort, int k) {
  d.script_running = false;
  d.configured = false;
  d.issued = false;
  d.rep.sdo_abort = abort;
  if (d.step < d.script.size()) {
    d.rep.sdo_index = d.script[d.step].index;
    d.rep.sdo_sub = d.script[d.step].sub;
  }
  event(NetworkEvent::kConfigFailed, k, abort);
  updateHealth(d);
}

bool DriveNetwork::checkStep(Drive& d, const Step& s) {
  const std::uint32_t v = d.sdo.valueU32();
  switch (s.check) {
    case Step::kNone:
      return true;
    case Step::kDeviceType:
      return (v & 0xFFFFU) == (kDeviceTypeServoDrive & 0xFFFFU);
    case Step::kDeviceName: {
      const std::size_t n = std::min<std::size_t>(d.sdo.size(), d.rep.device_name.size() - 1);
      std::fill(d.rep.device_name.begin(), d.rep.device_name.end(), '\0');
      for (std::size_t i = 0; i < n; ++i) d.rep.device_name[i] = static_cast<char>(d.sdo.data()[i]);
      return true;
    }
    case Step::kInitialStatus:
      d.rep.initial_statusword = static_cast<std::uint16_t>(v);
      return true;
    case Step::kErrorCode:
      if ((v & 0xFFFFU) != 0) d.drive_code = static_cast<std::uint16_t>(v);
      return true;
    case Step::kRatedTorque:
      return static_cast<double>(v) == std::nearbyint(d.cfg.scaling.rated_torque * 1000.0);
    case Step::kModeDisplay:
      return static_cast<std::int8_t>(v & 0xFFU) == kModeCyclicSynchronousTorque;
  }
  return true;
}

bool DriveNetwork::restStep(Drive& d, SdoResult r, std::int64_t now_ns, int k) {
  const bool timed_out = now_ns - d.rest_started_ns > cfg_.rest_timeout_ns;
  if (!d.rest_read_velocity) {  // 6041h
    if (r != SdoResult::kDone) {
      if (timed_out) failScript(d, d.sdo.abortCode(), k);
      return false;  // retried at the next poll, within the bound
    }
    const Cia402State st = stateFromStatusword(static_cast<std::uint16_t>(d.sdo.valueU32()));
    // Out of quick stop active by itself (ramp done, 605Ah 1..3) or in fault: nothing to wait.
    if (st != Cia402State::kQuickStopActive && st != Cia402State::kOperationEnabled) return true;
    if (!d.rest_no_velocity) {
      d.rest_read_velocity = true;
      d.rest_next_ns = now_ns;  // 606Ch at once
      return false;
    }
    if (timed_out) return true;  // no 606Ch: the bound is all there is
  } else {                       // 606Ch
    d.rest_read_velocity = false;
    if (r == SdoResult::kServerAbort) {
      d.rest_no_velocity = true;
    } else if (r == SdoResult::kDone) {
      const auto v = static_cast<std::int32_t>(d.sdo.valueU32());
      const double rest_counts = std::fabs(d.cfg.scaling.countsPerSecond(cfg_.rest_velocity));
      if (std::fabs(static_cast<double>(v)) <= rest_counts) return true;
      if (timed_out) {
        d.rep.check_value = static_cast<std::uint32_t>(v);
        failScript(d, sdo_abort::kDeviceState, k);
        return false;
      }
    } else if (timed_out) {
      failScript(d, d.sdo.abortCode(), k);
      return false;
    }
  }
  d.rest_next_ns = now_ns + cfg_.rest_poll_ns;
  return false;
}

void DriveNetwork::runScript(Drive& d, std::int64_t now_ns, FrameSink& out) {
  const int k = static_cast<int>(&d - drives_.data());
  while (d.script_running) {
    if (d.issued) {
      if (d.sdo.busy()) return;
      const Step& s = d.script[d.step];
      const SdoResult r = d.sdo.result();
      d.issued = false;
      if (s.kind == Step::kWaitRest) {
        if (!restStep(d, r, now_ns, k)) {
          if (!d.script_running) return;  // failed
          continue;                       // the next poll of the wait
        }
        ++d.step;
        d.attempts = 0;
        d.rest_started_ns = -1;
      } else if (r == SdoResult::kDone) {
        if (!checkStep(d, s)) {
          d.rep.check_value = d.sdo.valueU32();
          failScript(d, sdo_abort::kParameterIncompatible, k);
          return;
        }
        ++d.step;
        d.attempts = 0;
      } else if (r == SdoResult::kServerAbort) {
        if (!s.optional) {
          failScript(d, d.sdo.abortCode(), k);
          return;
        }
        ++d.step;
        d.attempts = 0;
      } else if (++d.attempts > cfg_.sdo_retries) {  // timeout or protocol error: retry
        failScript(d, d.sdo.abortCode(), k);
        return;
      }
    }
    if (d.step >= d.script.size()) {
      d.script_running = false;
      d.configured = true;
      d.reboot_latched = false;
      event(NetworkEvent::kBooted, k, 0);
      updateHealth(d);
      return;
    }
    const Step& s = d.script[d.step];
    if (s.kind == Step::kWaitRest) {
      if (d.rest_started_ns < 0) {
        // Only a drive found powered (operation enabled, quick stop active) may be moving.
        const Cia402State found = stateFromStatusword(d.rep.initial_statusword);
        if (found != Cia402State::kOperationEnabled && found != Cia402State::kQuickStopActive) {
          ++d.step;
          continue;
        }
        d.rest_started_ns = now_ns;
        d.rest_next_ns = now_ns;
        d.rest_read_velocity = false;
        d.rest_no_velocity = false;
      }
      if (now_ns < d.rest_next_ns) return;
      const std::uint16_t index = d.rest_read_velocity ? od::kVelocityActual : od::kStatusword;
      if (!d.sdo.upload(index, 0, now_ns, out)) return;
      d.issued = true;
      return;
    }
    if (s.kind == Step::kNmtStart) {
      out.push(encodeNmt(NmtCommand::kStart, d.cfg.node_id));
      d.operational = true;
      d.hb.start(now_ns);
      ++d.step;
      continue;
    }
    const bool ok = s.kind == Step::kUpload
                        ? d.sdo.upload(s.index, s.sub, now_ns, out)
                        : d.sdo.downloadValue(s.index, s.sub, s.value, s.bytes, now_ns, out);
    if (!ok) return;
    d.issued = true;
    return;
  }
}

void DriveNetwork::onFrame(const Frame& f, std::int64_t now_ns, FrameSink& out) {
  if (f.error()) {
    BusErrorInfo info;
    if (decodeBusError(f, info) == DecodeStatus::kOk && bus_.onErrorFrame(info)) {
      if (bus_.state() == BusState::kBusOff) bus_latched_ = true;
      event(NetworkEvent::kBusState, -1, static_cast<std::uint32_t>(bus_.state()));
      for (Drive& d : drives_) updateHealth(d);
    }
    return;
  }
  if (f.remote() || f.extended()) {
    ++unknown_frames_;
    return;
  }
  const CobIdClass c = classifyCobId(f.cobId());
  const int k = driveOfNode(c.node);
  if (k < 0) {
    ++unknown_frames_;
    return;
  }
  Drive& d = drives_[static_cast<std::size_t>(k)];
  switch (c.function) {
    case FunctionCode::kTpdo: {
      if (c.pdo_number == 2 && cfg_.velocity_pdo && d.operational) {
        std::array<std::uint32_t, kMaxMappedObjects> v{};
        if (unpackPdo(d.tpdo2, f, v.data()) != DecodeStatus::kOk) {
          ++d.rep.malformed_pdos;
          event(NetworkEvent::kPdoMalformed, k, f.len);
          return;
        }
        if (!cycle_open_) {  // no echo in TPDO2: the cycle boundary only
          lateTpdo(d, k, 4);
          return;
        }
        d.fb.velocity_counts = static_cast<std::int32_t>(v[0]);
        d.fb.velocity = d.cfg.scaling.jointVelocity(d.fb.velocity_counts);
        d.fb.velocity_fresh = true;
        return;
      }
      if (c.pdo_number != 1 || !d.operational) {
        ++unknown_frames_;
        return;
      }
      std::array<std::uint32_t, kMaxMappedObjects> v{};
      if (unpackPdo(d.tpdo, f, v.data()) != DecodeStatus::kOk) {
        ++d.rep.malformed_pdos;
        event(NetworkEvent::kPdoMalformed, k, f.len);
        return;
      }
      std::uint16_t sw = static_cast<std::uint16_t>(v[0]);
      if (!cycle_open_) {
        lateTpdo(d, k, 4);
        return;
      }
      if (cfg_.sync_counter > 0) {
        const auto echo = static_cast<std::uint32_t>(sw >> 14);
        if (echo != (sync_count_ & 3U)) {
          lateTpdo(d, k, echo);
          return;
        }
        sw &= 0x3FFFU;  // the echo is not part of the CiA 402 state
      }
      d.late_reported = false;
      d.fb.statusword = sw;
      d.fb.position_counts = static_cast<std::int32_t>(v[1]);
      d.fb.torque_permille = static_cast<std::int16_t>(v[2] & 0xFFFFU);
      d.fb.position = d.cfg.scaling.jointAngle(d.fb.position_counts);
      d.fb.torque = d.cfg.scaling.jointTorque(d.fb.torque_permille);
      d.fb.valid = true;
      d.fb.fresh = true;
      d.rep.state = stateFromStatusword(d.fb.statusword);
      return;
    }
    case FunctionCode::kEmcy: {
      int node = 0;
      Emergency e;
      if (decodeEmcy(f, node, e) != DecodeStatus::kOk) {
        ++unknown_frames_;
        return;
      }
      d.rep.last_emcy = e;
      ++d.rep.emcy_count;
      if (e.code != emcy_code::kNoError) {
        d.emcy_latched = true;
        d.drive_code = e.code;
      }
      event(NetworkEvent::kEmcy, k, e.code);
      updateHealth(d);
      return;
    }
    case FunctionCode::kHeartbeat: {
      int node = 0;
      NmtState st = NmtState::kBootUp;
      if (decodeHeartbeat(f, node, st) != DecodeStatus::kOk) {
        ++unknown_frames_;
        return;
      }
      const HeartbeatEvent ev = d.hb.onHeartbeat(st, now_ns);
      d.rep.nmt = st;
      if (st == NmtState::kBootUp && !d.script_running && (d.configured || d.operational)) {
        // A real reboot leaves the drive pre-operational and switched off. A boot-up frame that
        // was not one (garbage, another node) must not leave an enabled drive with its last
        // torque: beginCycle() goes on sending this drive controlword "disable voltage" with
        // zero torque, which an operational drive obeys and a pre-operational one ignores.
        d.reboot_latched = true;
        d.configured = false;
        d.operational = false;
        d.hb.stop();
        event(NetworkEvent::kRebooted, k, 0);
      } else if (ev == HeartbeatEvent::kRecovered) {
        event(NetworkEvent::kHeartbeatBack, k, 0);
      }
      updateHealth(d);
      return;
    }
    case FunctionCode::kSdoTx:
      d.sdo.onFrame(f, now_ns, out);
      runScript(d, now_ns, out);
      return;
    default:
      ++unknown_frames_;  // frames of another master, or garbage
      return;
  }
}

void DriveNetwork::poll(std::int64_t now_ns, FrameSink& out) {
  if (!started_) return;
  // No heartbeat while bus-off: the drives must see the master gone and stop by themselves.
  if (cfg_.master_heartbeat_period_ms > 0 && now_ns >= next_master_heartbeat_ && !bus_latched_) {
    out.push(encodeHeartbeat(cfg_.master_node_id, NmtState::kOperational));
    next_master_heartbeat_ =
        now_ns + static_cast<std::int64_t>(cfg_.master_heartbeat_period_ms) * 1'000'000;
  }
  for (std::size_t k = 0; k < drives_.size(); ++k) {
    Drive& d = drives_[k];
    d.sdo.poll(now_ns, out);
    runScript(d, now_ns, out);
    if (d.script_running && now_ns - d.script_started_ns > cfg_.boot_timeout_ns) {
      failScript(d, sdo_abort::kTimeout, static_cast<int>(k));
    }
    if (d.hb.poll(now_ns) == HeartbeatEvent::kTimeout) {
      d.hb_latched = true;
      event(NetworkEvent::kHeartbeatLost, static_cast<int>(k), 0);
    }
    updateHealth(d);
  }
}

void DriveNetwork::updateHealth(Drive& d) {
  DriveReport& r = d.rep;
  if (bus_latched_) {
    r.health = DriveHealth::kBusOff;
    r.fault_code =
        faultCode(FaultSource::kBus,
                  transport_latched_ ? std::uint16_t{0x8100} : emcy_code::kRecoveredFromBusOff);
  } else if (d.script_running) {
    r.health = DriveHealth::kBooting;
    r.fault_code = 0;
  } else if (!d.configured && d.reboot_latched) {
    r.health = DriveHealth::kRebooted;
    r.fault_code = faultCode(FaultSource::kHeartbeat, 0);
  } else if (!d.configured) {
    r.health = DriveHealth::kConfigFailed;
    r.fault_code = faultCode(FaultSource::kConfig, static_cast<std::uint16_t>(r.sdo_index));
  } else if (d.hb_latched) {
    r.health = DriveHealth::kHeartbeatLost;
    r.fault_code = faultCode(FaultSource::kHeartbeat, emcy_code::kHeartbeatError);
  } else if (d.pdo_latched) {
    r.health = DriveHealth::kPdoMissing;
    r.fault_code =
        faultCode(FaultSource::kPdo, r.malformed_pdos > 0 && d.fb.valid ? emcy_code::kPdoLength
                                                                        : emcy_code::kRpdoTimeout);
  } else if (d.emcy_latched || d.fault_seen) {
    r.health = DriveHealth::kFault;
    r.fault_code =
        faultCode(FaultSource::kDrive, d.drive_code != 0 ? d.drive_code : emcy_code::kGeneric);
  } else if (d.refused_latched) {
    r.health = DriveHealth::kRefused;
    r.fault_code =
        faultCode(FaultSource::kStateMachine, static_cast<std::uint16_t>(statusBits(r.state)));
  } else {
    r.health = DriveHealth::kOk;
    r.fault_code = 0;
  }
}

void DriveNetwork::beginCycle(const double* torque, std::int64_t now_ns, FrameSink& out) {
  ++cycles_;
  cycle_open_ = true;
  PdoMapping rpdo;
  for (const PdoMapEntry& e : kRpdoEntries) rpdo.add(e.index, e.sub, e.bits);
  for (std::size_t k = 0; k < drives_.size(); ++k) {
    Drive& d = drives_[k];
    d.fb.fresh = false;
    d.fb.velocity_fresh = false;
    if (bus_latched_) continue;
    if (!d.operational) {
      if (d.reboot_latched) {  // see the boot-up case in onFrame()
        const std::uint32_t off[2] = {controlword::kDisableVoltage, 0};
        Frame f;
        f.id = rpdoCobId(1, d.cfg.node_id);
        packPdo(rpdo, off, f);
        out.push(f);
      }
      continue;
    }
    const std::uint16_t cw = d.seq.update(d.fb.statusword, now_ns);
    std::int16_t pm = 0;
    if (d.seq.target() == DriveTarget::kEnabled && d.rep.health == DriveHealth::kOk &&
        stateFromStatusword(d.fb.statusword) == Cia402State::kOperationEnabled &&
        std::isfinite(torque[k])) {
      const double lim = d.cfg.torque_limit;
      pm = d.cfg.scaling.permille(std::clamp(torque[k], -lim, lim));
    }
    const std::uint32_t values[2] = {cw, static_cast<std::uint16_t>(pm)};
    Frame f;
    f.id = rpdoCobId(1, d.cfg.node_id);
    packPdo(rpdo, values, f);
    out.push(f);
  }
  if (bus_latched_) return;     // nothing goes out on a bus that is off
  if (cfg_.sync_counter > 0) {  // CiA 301: 1, 2, ..., 1019h, 1, ...
    sync_count_ = sync_count_ >= cfg_.sync_counter ? std::uint8_t{1}
                                                   : static_cast<std::uint8_t>(sync_count_ + 1);
    out.push(encodeSync(sync_count_));
  } else {
    out.push(encodeSync());
  }
}

bool DriveNetwork::cycleComplete() const {
  if (bus_latched_) return true;
  const bool need_velocity = cfg_.velocity_pdo;
  return std::all_of(drives_.begin(), drives_.end(), [need_velocity](const Drive& d) {
    return !d.operational || d.pdo_latched || d.hb_latched ||
           (d.fb.fresh && (!need_velocity || d.fb.velocity_fresh));
  });
}

void DriveNetwork::endCycle(std::int64_t now_ns) {
  (void)now_ns;
  cycle_open_ = false;
  for (std::size_t k = 0; k < drives_.size(); ++k) {
    Drive& d = drives_[k];
    if (!d.operational || bus_latched_) {
      updateHealth(d);
      continue;
    }
    if (d.fb.fresh) {
      d.missed = 0;
    } else {
      ++d.missed;
      ++d.rep.missed_pdos;
      if (d.missed >= cfg_.missed_pdo_limit && !d.pdo_latched) {
        d.pdo_latched = true;
        event(NetworkEvent::kPdoMissing, static_cast<int>(k), 0);
      }
    }
    if (d.fb.valid) {
      const Cia402State s = stateFromStatusword(d.fb.statusword);
      d.rep.state = s;
      // A drive leaves fault only by the reset edge the operator's reset sends (T15), so the
      // state it shows is the fault's latch.
      const bool in_fault = s == Cia402State::kFault || s == Cia402State::kFaultReactionActive;
      if (in_fault && !d.fault_seen)
        event(NetworkEvent::kDriveFault, static_cast<int>(k), d.drive_code);
      d.fault_seen = in_fault;
    }
    d.rep.sequencer = d.seq.status();
    if (d.seq.status() == SequencerStatus::kTimedOut && !d.refused_latched) {
      d.refused_latched = true;
      event(NetworkEvent::kRefused, static_cast<int>(k), static_cast<std::uint32_t>(d.rep.state));
    }
    updateHealth(d);
  }
}

void DriveNetwork::onTransportFailure(std::uint32_t failed_cycles) {
  if (transport_latched_) return;
  transport_latched_ = true;
  bus_latched_ = true;
  event(NetworkEvent::kTransportFailed, -1, failed_cycles);
  for (Drive& d : drives_) updateHealth(d);
}

void DriveNetwork::reset(std::int64_t now_ns, FrameSink& out) {
  transport_latched_ = false;
  if (bus_.state() != BusState::kBusOff) bus_latched_ = false;
  for (Drive& d : drives_) {
    d.emcy_latched = false;
    d.refused_latched = false;
    d.pdo_latched = false;
    d.missed = 0;
    d.seq.requestFaultReset(now_ns);  // an edge only if the drive shows a fault
    if (d.hb_latched && !d.hb.timedOut()) d.hb_latched = false;
    if (!d.script_running && (!d.configured || d.hb_latched)) {
      d.hb_latched = false;
      out.push(encodeNmt(NmtCommand::kEnterPreOperational, d.cfg.node_id));
      startScript(d, now_ns, out);
      runScript(d, now_ns, out);
    } else if (d.configured && d.hb.seen() && d.rep.nmt != NmtState::kOperational) {
      out.push(encodeNmt(NmtCommand::kStart, d.cfg.node_id));
    }
    if (d.fb.valid && stateFromStatusword(d.fb.statusword) != Cia402State::kFault) d.drive_code = 0;
    updateHealth(d);
  }
}

}  // namespace pkm::canopen
