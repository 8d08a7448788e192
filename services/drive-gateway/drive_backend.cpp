#include "drive_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "can_cycle_io.hpp"
#include "pkm/canopen/drive_network.hpp"
#include "pkm/canopen/transport.hpp"

namespace pkm::svc {

namespace {

const char* eventText(canopen::NetworkEvent::Kind k) {
  using E = canopen::NetworkEvent;
  switch (k) {
    case E::kBooted:
      return "drive configured and started (drive, -)";
    case E::kConfigFailed:
      return "drive start-up failed (drive, SDO abort code)";
    case E::kEmcy:
      return "EMCY (drive, error code)";
    case E::kHeartbeatLost:
      return "heartbeat lost (drive)";
    case E::kHeartbeatBack:
      return "heartbeat back (drive)";
    case E::kRebooted:
      return "drive rebooted, configuration lost (drive)";
    case E::kPdoMissing:
      return "no TPDO from drive (drive)";
    case E::kPdoMalformed:
      return "malformed TPDO (drive, length)";
    case E::kPdoLate:
      return "late TPDO of an earlier SYNC, dropped (drive, SYNC echo, 4: no cycle open)";
    case E::kRefused:
      return "drive does not follow the state machine (drive, CiA 402 state)";
    case E::kDriveFault:
      return "drive in fault (drive, error code)";
    case E::kBusState:
      return "CAN bus state (-, 0 active 1 warning 2 passive 3 bus-off)";
    case E::kTransportFailed:
      return "CAN transport cannot send: every drive unreachable (-, failed cycles)";
    case E::kUnknownFrame:
      return "unknown frame";
  }
  return "network event";
}

class DriveBackend final : public GatewayBackend {
 public:
  DriveBackend(const model::Mechanism& m, const GatewayConfig& cfg,
               const canopen::CanBusConfig& bus, const std::string& spec, bool lockstep)
      : can_(bus), lockstep_(lockstep) {
    n_ = static_cast<int>(m.actuated.size());
    period_ns_ = static_cast<long long>(std::llround(cfg.period * 1e9));
    can_.network.period_ns = period_ns_;
    network_.configure(can_.network);
    if (network_.size() != n_) throw std::runtime_error("drives_can: one drive per actuated joint");
    canopen::requireCyclicFit(can_.network, can_.bitrate);  // before the bus is touched
    port_ = canopen::openTransport(spec, canopen::TransportRole::kNode);
    io_.attach(*port_);
    const canopen::BusLoadBudget b = canopen::busLoadBudget(can_.network, can_.bitrate);
    spdlog::info(
        "pkm-drive-gateway: {} drives on {}: {} frames per cycle, worst case {} bits with stuff "
        "bits = "
        "{:.1f}% of {} bit/s at {:.0f} Hz; last cyclic frame done after at most {} bits (one "
        "heartbeat "
        "blocking); heartbeats add {:.2f}% on average",
        network_.size(), port_->describe(), b.frames_per_cycle, b.bits_per_cycle,
        100.0 * b.cyclic_load, can_.bitrate, 1.0 / cfg.period, b.worst_completion_bits,
        100.0 * (b.total_load - b.cyclic_load));
  }

  bool start(const std::atomic<bool>& stop, GatewayContext& ctx) override {
    network_.start(io_.nowNs(), out_);
    io_.flush();
    while (!stop.load() && !network_.booted())
      serviceFor(5'000'000, ctx, [&] { return network_.booted(); });
    for (int k = 0; k < n_; ++k) {
      const canopen::DriveReport& r = network_.report(k);
      const canopen::DriveConfig& d = network_.config().drives[static_cast<std::size_t>(k)];
      if (network_.operational(k)) {
        spdlog::info(
            "pkm-drive-gateway: {} (node {}): '{}', found {} (statusword 0x{:04x}), configured",
            d.name, d.node_id, r.device_name.data(),
            canopen::toString(canopen::stateFromStatusword(r.initial_statusword)),
            r.initial_statusword);
      } else {
        spdlog::error(
            "pkm-drive-gateway: {} (node {}): start-up failed at {:04x}h:{:02x}: {} (0x{:08x})",
            d.name, d.node_id, r.sdo_index, r.sdo_sub, canopen::describeSdoAbort(r.sdo_abort),
            r.sdo_abort);
      }
    }
    return !stop.load();
  }

  // Sends the cycle (RPDOs + SYNC) and waits for the TPDOs.
  void write(const GatewayCommand& c, GatewayContext& ctx) override {
    // What came in since the last cycle closed, first: a TPDO of that cycle's SYNC that came
    // too late is counted late here, not taken as this cycle's answer (drive_network.hpp).
    io_.drain();
    const long long now = io_.nowNs();
    for (int k = 0; k < n_; ++k) network_.setTarget(k, targetFor(k, c.gate, c.tripped), now);
    network_.beginCycle(c.torque.data(), now, out_);
    io_.flush();
    const long long window = lockstep_ ? can_.tpdo_timeout_ns
                                       : std::min<long long>(can_.tpdo_timeout_ns, period_ns_ / 2);
    serviceFor(window, ctx, [&] { return network_.cycleComplete(); });
    network_.endCycle(io_.nowNs());
    io_.checkTransport();
    handleEvents(ctx);
  }

  void read(GatewayFeedback& fb) override {
    for (int k = 0; k < n_; ++k) {
      const canopen::DriveFeedback& f = network_.feedback(k);
      if (f.valid) fb.position(k) = f.position;
      fb.torque(k) = f.torque;
      // 606Ch where it is mapped (velocity_pdo), else the node's backward difference of 6064h.
      const bool measured = network_.config().velocity_pdo && f.velocity_fresh;
      fb.velocity_measured[static_cast<std::size_t>(k)] = measured;
      if (measured) fb.velocity(k) = f.velocity;
    }
  }

  void serviceIdle(GatewayContext& ctx) override {
    serviceFor(0, ctx, [] { return true; });
  }

  void reset(GatewayContext& /*ctx*/) override {
    network_.reset(io_.nowNs(), out_);  // fault reset edges, reconfiguration
    io_.flush();
  }

  // Disables every drive (disable voltage actuated at SYNC), then stops PDOs.
  void shutdown(GatewayContext& ctx) override {
    const kin::ActuatorVector zero = kin::ActuatorVector::Zero(n_);
    for (int i = 0; i < 3; ++i) {
      const long long now = io_.nowNs();
      for (int k = 0; k < n_; ++k) network_.setTarget(k, canopen::DriveTarget::kDisabled, now);
      network_.beginCycle(zero.data(), now, out_);
      io_.flush();
      serviceFor(can_.tpdo_timeout_ns, ctx, [&] { return network_.cycleComplete(); });
      network_.endCycle(io_.nowNs());
    }
    out_.push(canopen::encodeNmt(canopen::NmtCommand::kEnterPreOperational, 0));
    io_.flush();
    handleEvents(ctx);
  }

  bool faulted(int k) const override {
    return network_.report(k).health != canopen::DriveHealth::kOk;
  }

  DriveState driveState(int k, const OperatorGate& gate, bool tripped) const override {
    if (gate.faulted(k) || faulted(k)) return DriveState::kFault;
    switch (network_.report(k).state) {
      case canopen::Cia402State::kOperationEnabled:
        return tripped ? DriveState::kQuickStop : DriveState::kEnabled;
      case canopen::Cia402State::kQuickStopActive:
        return DriveState::kQuickStop;
      case canopen::Cia402State::kFault:
      case canopen::Cia402State::kFaultReactionActive:
        return DriveState::kFault;
      default:
        return gate.enabled() && !gate.estop() && tripped ? DriveState::kQuickStop
                                                          : DriveState::kDisabled;
    }
  }

  std::uint32_t faultCode(int k, const OperatorGate& gate) const override {
    if (network_.report(k).fault_code != 0) return network_.report(k).fault_code;
    return gate.faulted(k) ? 0x5400U : 0U;
  }

  // The faulted drives in words, else the bus state, else why nothing runs.
  const char* statusMessage(const OperatorGate& gate, const char* /*reason*/) const override {
    char* buf = message_.data();
    constexpr std::size_t kSize = sizeof(message_);
    int w = 0;
    for (int k = 0; k < n_ && w < static_cast<int>(kSize) - 1; ++k) {
      if (!gate.faulted(k) && !faulted(k)) continue;
      const canopen::DriveReport& r = network_.report(k);
      const canopen::DriveConfig& d = network_.config().drives[static_cast<std::size_t>(k)];
      const char* what =
          gate.faulted(k) ? "marked faulted by the operator" : canopen::toString(r.health);
      int c = 0;
      if (r.health == canopen::DriveHealth::kFault) {
        c = std::snprintf(
            buf + w, kSize - static_cast<std::size_t>(w), "%s%s (node %d): %s 0x%04x %s",
            w ? "; " : "", d.name.c_str(), d.node_id, what,
            static_cast<unsigned>(r.fault_code & 0xFFFFU),
            canopen::describeEmcy(static_cast<std::uint16_t>(r.fault_code & 0xFFFFU)));
      } else if (r.health == canopen::DriveHealth::kConfigFailed) {
        c = std::snprintf(buf + w, kSize - static_cast<std::size_t>(w),
                          "%s%s (node %d): %s at %04xh: %s", w ? "; " : "", d.name.c_str(),
                          d.node_id, what, static_cast<unsigned>(r.sdo_index),
                          canopen::describeSdoAbort(r.sdo_abort));
      } else {
        c = std::snprintf(buf + w, kSize - static_cast<std::size_t>(w), "%s%s (node %d): %s",
                          w ? "; " : "", d.name.c_str(), d.node_id, what);
      }
      if (c < 0) break;
      w = std::min(w + c, static_cast<int>(kSize) - 1);
    }
    if (w == 0 && network_.busState() != canopen::BusState::kErrorActive) {
      w = std::snprintf(buf, kSize, "CAN %s", canopen::toString(network_.busState()));
    }
    if (w == 0 && (gate.estop() || !gate.enabled())) {
      w = std::snprintf(buf, kSize, "%s", gate.reason());  // why nothing runs
    }
    buf[std::min(w, 127)] = '\0';  // drive_status.message is a string<128>
    return buf;
  }

  const char* watchdogReason() const override { return "watchdog: no valid command, quick stop"; }
  const char* watchdogLogText() const override {
    return "watchdog: quick stop (cycles since the last valid command, since its cycle)";
  }

 private:
  canopen::DriveTarget targetFor(int k, const OperatorGate& gate, bool tripped) const {
    using T = canopen::DriveTarget;
    if (gate.faulted(k) || faulted(k)) return T::kDisabled;
    if (gate.estop()) return T::kQuickStop;
    if (!gate.enabled()) return T::kDisabled;
    if (tripped) {
      const canopen::Cia402State s = network_.report(k).state;
      return s == canopen::Cia402State::kOperationEnabled ||
                     s == canopen::Cia402State::kQuickStopActive
                 ? T::kQuickStop
                 : T::kSwitchedOn;
    }
    return T::kEnabled;
  }

  void handleEvents(GatewayContext& ctx) {
    canopen::NetworkEvent e;
    while (network_.nextEvent(e)) {
      if (e.kind == canopen::NetworkEvent::kUnknownFrame) continue;
      const bool bad = e.kind != canopen::NetworkEvent::kBooted &&
                       e.kind != canopen::NetworkEvent::kHeartbeatBack &&
                       !(e.kind == canopen::NetworkEvent::kEmcy && e.value == 0);
      const Level level = e.kind == canopen::NetworkEvent::kPdoLate ? Level::kWarn
                          : bad                                     ? Level::kError
                                                                    : Level::kInfo;
      ctx.event(
          level, eventText(e.kind),
          e.drive >= 0 ? network_.config().drives[static_cast<std::size_t>(e.drive)].node_id : -1,
          static_cast<double>(e.value));
    }
  }

  /// Receives and polls until timeout_ns passes (or `until` returns true).
  template <class Pred>
  void serviceFor(long long timeout_ns, GatewayContext& ctx, Pred until) {
    io_.serviceFor(timeout_ns, until);
    handleEvents(ctx);
  }

  canopen::CanBusConfig can_;
  bool lockstep_;
  int n_ = 0;
  long long period_ns_ = 1000000;
  canopen::DriveNetwork network_;
  mutable std::array<char, 200> message_{};  ///< statusMessage's text
  std::unique_ptr<canopen::CanTransport> port_;
  CanCycleIo::Queue out_;
  CanCycleIo io_{network_, out_};
};

}  // namespace

std::unique_ptr<GatewayBackend> makeDriveBackend(const model::Mechanism& m,
                                                 const GatewayConfig& cfg,
                                                 const canopen::CanBusConfig& can,
                                                 const std::string& transport_spec, bool lockstep) {
  return std::make_unique<DriveBackend>(m, cfg, can, transport_spec, lockstep);
}

}  // namespace pkm::svc
