// pkm-can-cycle: the drive gateway's CAN side without DDS, for the tests on a real SocketCAN
// stack (tests/guest): the gateway's DriveNetwork and CanCycleIo (services/drive-gateway) over
// a transport, against pkm-drive-emulator as another process. Start-up (NMT, the SDO
// configuration of every drive), enable, then the cyclic exchange (RPDO per drive, SYNC, TPDO
// per drive) with a constant torque; on the way out the drives are disabled and put
// pre-operational, as the gateway does.
//
//   pkm-can-cycle --config FILE --transport socketcan:vcan0 [--cycles N] [--period-ms P]
//                 [--torque T] [--timeout-scale K]
//
// --timeout-scale K multiplies every supervision timeout of drives_can: (SDO, boot, heartbeats
// both ways, CiA 402 transitions, TPDO wait) by K: an emulated guest (TCG) on a loaded host runs
// many times slower than the rig, and the timeouts are not what these tests are about.
// --cycles 0 runs until SIGTERM / SIGINT. SIGUSR1 is the operator's reset (DriveNetwork::reset).
// Prints one line per event, per change of a drive's health, and a summary at the end:
//   summary cycles=N complete=C unknown_frames=U missed_pdos=M malformed_pdos=X usable=K/3 ...
// Exit 0 when it ran (the tests judge the lines and the bus), 1 when the drives did not come up
// (start-up failed, or not enabled within 10 s), 2 on a usage error.
// A test tool: it prints from the loop (the gateway hands its events to a logger thread).

#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "can_cycle_io.hpp"
#include "pkm/canopen/can_config.hpp"
#include "pkm/canopen/cia402.hpp"
#include "pkm/canopen/nmt.hpp"
#include "pkm/model/config_loader.hpp"

namespace {

using namespace pkm;
using svc::CanCycleIo;

volatile sig_atomic_t g_stop = 0;
volatile sig_atomic_t g_reset = 0;

void onSignal(int sig) {
  if (sig == SIGUSR1) {
    g_reset = 1;
  } else {
    g_stop = 1;
  }
}

void sleepUntil(long long deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !g_stop) {
  }
}

const char* eventName(canopen::NetworkEvent::Kind k) {
  using E = canopen::NetworkEvent;
  switch (k) {
    case E::kBooted:
      return "booted";
    case E::kConfigFailed:
      return "config-failed";
    case E::kEmcy:
      return "emcy";
    case E::kHeartbeatLost:
      return "heartbeat-lost";
    case E::kHeartbeatBack:
      return "heartbeat-back";
    case E::kRebooted:
      return "rebooted";
    case E::kPdoMissing:
      return "pdo-missing";
    case E::kPdoMalformed:
      return "pdo-malformed";
    case E::kPdoLate:
      return "pdo-late";
    case E::kRefused:
      return "refused";
    case E::kDriveFault:
      return "drive-fault";
    case E::kBusState:
      return "bus-state";
    case E::kTransportFailed:
      return "transport-failed";
    case E::kUnknownFrame:
      return "unknown-frame";
  }
  return "event";
}

struct Options {
  std::string config, transport;
  long long cycles = 1000;
  double period_ms = 5.0;
  double torque = 0.1;
  int timeout_scale = 1;
};

int usage(const char* why) {
  std::fprintf(stderr,
               "pkm-can-cycle: %s\nusage: pkm-can-cycle --config FILE --transport SPEC "
               "[--cycles N] [--period-ms P] [--torque T] [--timeout-scale K]\n",
               why);
  return 2;
}

class Driver {
 public:
  Driver(const canopen::CanBusConfig& can, canopen::CanTransport& port, const Options& o)
      : can_(can), port_(port), o_(o) {
    network_.configure(can_.network);
    io_.attach(port_);
    n_ = network_.size();
    last_code_.assign(static_cast<std::size_t>(n_), 0xFFFFFFFFU);
    last_health_.assign(static_cast<std::size_t>(n_), canopen::DriveHealth::kBooting);
    tau_.assign(static_cast<std::size_t>(n_), 0.0);
    period_ns_ = static_cast<long long>(o_.period_ms * 1e6);
  }

  bool boot() {
    network_.start(CanCycleIo::nowNs(), out_);
    io_.flush();
    while (!g_stop && !network_.booted()) {
      io_.serviceFor(5'000'000, [&] { return network_.booted(); });
      report();
    }
    bool ok = true;
    for (int k = 0; k < n_; ++k) {
      const canopen::DriveReport& r = network_.report(k);
      const int node = network_.config().drives[static_cast<std::size_t>(k)].node_id;
      if (network_.operational(k)) {
        std::printf("configured drive %d node %d '%s' found statusword 0x%04x\n", k, node,
                    r.device_name.data(), r.initial_statusword);
      } else {
        std::printf("start-up failed drive %d node %d at %04xh:%02x abort 0x%08x\n", k, node,
                    r.sdo_index, r.sdo_sub, r.sdo_abort);
        ok = false;
      }
    }
    return ok && !g_stop;
  }

  /// Cycles until every drive is in operation enabled (or 10 s).
  bool enable() {
    const long long end = CanCycleIo::nowNs() + 10'000'000'000LL;
    deadline_ = CanCycleIo::nowNs() + period_ns_;
    while (!g_stop && CanCycleIo::nowNs() < end) {
      cycle(0.0);
      if (allEnabled()) {
        std::printf("enabled at cycle %lld unknown_frames=%llu\n", cycles_,
                    static_cast<unsigned long long>(network_.unknownFrames()));
        return true;
      }
    }
    std::printf("not enabled within 10 s\n");
    return false;
  }

  void run() {
    const long long start = cycles_;
    complete_ = 0;  // from here on: the counted cycles
    missed_at_start_ = missedPdos();
    bool resetting = false;
    while (!g_stop && (o_.cycles == 0 || cycles_ - start < o_.cycles)) {
      if (g_reset) {
        g_reset = 0;
        network_.reset(CanCycleIo::nowNs(), out_);
        io_.flush();
        std::printf("reset at cycle %lld\n", cycles_);
        resetting = true;
      }
      cycle(o_.torque);
      if (resetting && allEnabled()) {
        std::printf("recovered at cycle %lld: every drive usable and enabled\n", cycles_);
        resetting = false;
      }
    }
    counted_ = cycles_ - start;
  }

  void shutdown() {
    for (int i = 0; i < 3; ++i) {
      const long long now = CanCycleIo::nowNs();
      for (int k = 0; k < n_; ++k) {
        network_.setTarget(k, canopen::DriveTarget::kDisabled, now);
        tau_[static_cast<std::size_t>(k)] = 0.0;
      }
      network_.beginCycle(tau_.data(), now, out_);
      io_.flush();
      io_.serviceFor(can_.tpdo_timeout_ns, [&] { return network_.cycleComplete(); });
      network_.endCycle(CanCycleIo::nowNs());
    }
    out_.push(canopen::encodeNmt(canopen::NmtCommand::kEnterPreOperational, 0));
    io_.flush();
    report();
  }

  std::uint64_t missedPdos() const {
    std::uint64_t missed = 0;
    for (int k = 0; k < n_; ++k) missed += network_.report(k).missed_pdos;
    return missed;
  }

  /// Of the counted cycles (after enable): cycles, complete ones, TPDOs missed.
  void summary() const {
    const std::uint64_t missed = missedPdos() - missed_at_start_;
    std::uint64_t malformed = 0;
    int usable = 0;
    for (int k = 0; k < n_; ++k) {
      malformed += network_.report(k).malformed_pdos;
      if (network_.usable(k)) ++usable;
    }
    const canopen::TransportCounters& c = port_.counters();
    std::printf(
        "summary cycles=%lld complete=%lld unknown_frames=%llu missed_pdos=%llu "
        "malformed_pdos=%llu usable=%d/%d send_failures=%llu received=%llu sent=%llu\n",
        counted_, complete_, static_cast<unsigned long long>(network_.unknownFrames()),
        static_cast<unsigned long long>(missed), static_cast<unsigned long long>(malformed), usable,
        n_, static_cast<unsigned long long>(io_.sendFailures()),
        static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.sent));
  }

 private:
  bool allEnabled() const {
    for (int k = 0; k < n_; ++k) {
      if (!network_.usable(k) ||
          network_.report(k).state != canopen::Cia402State::kOperationEnabled)
        return false;
    }
    return true;
  }

  // One cycle of the gateway: targets, RPDOs + SYNC, TPDOs, supervision; then the next period.
  void cycle(double torque) {
    const long long now = CanCycleIo::nowNs();
    for (int k = 0; k < n_; ++k) {
      const bool ok = network_.usable(k);
      network_.setTarget(k, ok ? canopen::DriveTarget::kEnabled : canopen::DriveTarget::kDisabled,
                         now);
      tau_[static_cast<std::size_t>(k)] = ok ? torque : 0.0;
    }
    io_.drain();  // late TPDOs of the last cycle, before this SYNC (drive_network.hpp)
    network_.beginCycle(tau_.data(), now, out_);
    io_.flush();
    io_.serviceFor(can_.tpdo_timeout_ns, [&] { return network_.cycleComplete(); });
    if (network_.cycleComplete() && !network_.transportFailed()) ++complete_;
    network_.endCycle(CanCycleIo::nowNs());
    io_.checkTransport();
    ++cycles_;
    report();
    if (cycles_ % 100 == 0) {
      std::printf("status cycle=%lld complete=%lld unknown_frames=%llu \n", cycles_, complete_,
                  static_cast<unsigned long long>(network_.unknownFrames()));
    }
    deadline_ += period_ns_;
    if (CanCycleIo::nowNs() > deadline_ + 100 * period_ns_) deadline_ = CanCycleIo::nowNs();
    sleepUntil(deadline_);
  }

  void report() {
    canopen::NetworkEvent e;
    while (network_.nextEvent(e)) {
      if (e.kind == canopen::NetworkEvent::kUnknownFrame) continue;
      std::printf("event %s drive %d value 0x%x cycle %lld\n", eventName(e.kind), e.drive, e.value,
                  cycles_);
    }
    for (int k = 0; k < n_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const canopen::DriveReport& r = network_.report(k);
      if (r.fault_code == last_code_[i] && r.health == last_health_[i]) continue;
      last_code_[i] = r.fault_code;
      last_health_[i] = r.health;
      std::printf("health drive %d node %d %s code 0x%08x cycle %lld\n", k,
                  network_.config().drives[i].node_id, canopen::toString(r.health), r.fault_code,
                  cycles_);
    }
  }

  const canopen::CanBusConfig& can_;
  canopen::CanTransport& port_;
  Options o_;
  canopen::DriveNetwork network_;
  svc::CanCycleIo::Queue out_;
  svc::CanCycleIo io_{network_, out_};
  int n_ = 0;
  std::vector<std::uint32_t> last_code_;
  std::vector<canopen::DriveHealth> last_health_;
  std::vector<double> tau_;
  std::uint64_t missed_at_start_ = 0;
  long long period_ns_ = 5'000'000, deadline_ = 0, cycles_ = 0, counted_ = 0, complete_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value for " + a).c_str());
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--config") {
      o.config = v;
    } else if (a == "--transport") {
      o.transport = v;
    } else if (a == "--cycles") {
      o.cycles = std::strtoll(v.c_str(), &end, 10);
      if (*end != '\0' || o.cycles < 0) return usage("--cycles: not a count");
    } else if (a == "--period-ms") {
      o.period_ms = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(o.period_ms >= 0.1 && o.period_ms <= 1000)) {
        return usage("--period-ms: not in 0.1..1000");
      }
    } else if (a == "--torque") {
      o.torque = std::strtod(v.c_str(), &end);
      if (*end != '\0') return usage("--torque: not a number");
    } else if (a == "--timeout-scale") {
      o.timeout_scale = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (*end != '\0' || o.timeout_scale < 1 || o.timeout_scale > 100) {
        return usage("--timeout-scale: not in 1..100");
      }
    } else {
      return usage(("unknown argument " + a).c_str());
    }
  }
  if (o.config.empty() || o.transport.empty()) return usage("--config and --transport are needed");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGUSR1, &sa, nullptr);
  try {
    const auto mechanism = model::loadMechanism(o.config);
    canopen::CanBusConfig can = canopen::loadCanConfig(o.config, mechanism);
    can.network.period_ns = static_cast<std::int64_t>(o.period_ms * 1e6);
    const int k = o.timeout_scale;
    can.network.sdo_timeout_ns *= k;
    can.network.boot_timeout_ns *= k;
    can.network.heartbeat_timeout_ns *= k;
    can.network.master_heartbeat_timeout_ms *= k;
    can.network.transition_timeout_ns *= k;
    can.tpdo_timeout_ns *= k;
    auto port = canopen::openTransport(o.transport, canopen::TransportRole::kNode);
    Driver d(can, *port, o);
    std::printf("pkm-can-cycle: %s, %.1f ms period, timeouts x%d\n", port->describe().c_str(),
                o.period_ms, k);
    if (!d.boot() || !d.enable()) {
      d.shutdown();
      d.summary();
      return 1;
    }
    d.run();
    d.shutdown();
    d.summary();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkm-can-cycle: %s\n", e.what());
    return 1;
  }
  return 0;
}
