#include "drive_gateway_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <spdlog/spdlog.h>

#include "can_cycle_io.hpp"
#include "event_log.hpp"
#include "gateway_safety.hpp"
#include "operator_gate.hpp"
#include "pkm/canopen/drive_network.hpp"
#include "pkm/dds/endpoint.hpp"

namespace pkm::svc {

namespace {

SafetyLimits limitsFrom(const model::Mechanism& m, const SimGatewayConfig& cfg) {
  SafetyLimits s;
  s.num_drives = static_cast<int>(m.actuated.size());
  for (int k = 0; k < s.num_drives; ++k) {
    const int j = m.actuated[static_cast<std::size_t>(k)];
    s.joint[static_cast<std::size_t>(k)] = j;
    const model::Drive* d = m.driveFor(j);
    if (d == nullptr) {
      throw std::runtime_error("actuated joint " + model::jointName(j, m.numChains()) +
                               " has no drive in the config (the gateway needs its limits)");
    }
    s.torque_limit[static_cast<std::size_t>(k)] = d->torque_limit;
  }
  s.reject_factor = cfg.reject_factor;
  s.stale_cycles = cfg.stale_cycles;
  s.watchdog_cycles = cfg.watchdog_cycles;
  return s;
}

void sleepUntil(long long deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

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

}  // namespace

struct DriveGatewayNode::Impl {
  Impl(const model::Mechanism& mech, const SimGatewayConfig& c, const canopen::CanBusConfig& bus,
       const std::string& spec, const ServiceArgs& args)
      : m(mech),
        cfg(c),
        can(bus),
        lockstep(args.lockstep),
        participant(participantOptions(args, "pkm-drive-gateway")),
        js_writer(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "writer", lockstep)),
        status_writer(participant, dds::kDriveStatusTopic, "drive_status_writer"),
        cmd_reader(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "reader", lockstep)),
        op_reader(participant, dds::kOperatorCommandTopic, "operator_command_reader"),
        sup_reader(participant, dds::kSupervisorStateTopic, "supervisor_state_reader"),
        guard(limitsFrom(mech, c)) {
    n = guard.limits().num_drives;
    period_ns = static_cast<long long>(std::llround(cfg.period * 1e9));
    can.network.period_ns = period_ns;
    network.configure(can.network);
    if (network.size() != n) throw std::runtime_error("drives_can: one drive per actuated joint");
    port = canopen::openTransport(spec, canopen::TransportRole::kNode);
    io.attach(*port);
    tau_next.setZero(n);
    tau_cmd.setZero(n);
    qa.setZero(n);
    qa_prev.setZero(n);
    js.joint().assign(guard.limits().joint.begin(), guard.limits().joint.begin() + n);
    js.position().resize(static_cast<std::size_t>(n));
    js.velocity().resize(static_cast<std::size_t>(n));
    js.torque().resize(static_cast<std::size_t>(n));
    js.drive_state().resize(static_cast<std::size_t>(n));
    ds.joint() = js.joint();
    ds.state().resize(static_cast<std::size_t>(n));
    ds.fault_code().resize(static_cast<std::size_t>(n));
    cmd.joint().reserve(kin::kMaxJoints);
    cmd.torque().reserve(kin::kMaxJoints);
    status_every = std::max<long long>(1, std::llround(cfg.status_period / cfg.period));
    const canopen::BusLoadBudget b = canopen::busLoadBudget(can.network, can.bitrate);
    spdlog::info(
        "pkm-drive-gateway: {} drives on {}: {} frames per cycle, worst case {} bits with stuff "
        "bits = "
        "{:.1f}% of {} bit/s at {:.0f} Hz; last cyclic frame done after at most {} bits (one "
        "heartbeat "
        "blocking); heartbeats add {:.2f}% on average",
        network.size(), port->describe(), b.frames_per_cycle, b.bits_per_cycle,
        100.0 * b.cyclic_load, can.bitrate, 1.0 / cfg.period, b.worst_completion_bits,
        100.0 * (b.total_load - b.cyclic_load));
    if (b.worst_completion_bits > can.bitrate * cfg.period) {
      spdlog::warn("pkm-drive-gateway: the cyclic frames may not fit in one period at {} bit/s",
                   can.bitrate);
    }
  }

  // ---- CAN (can_cycle_io.hpp) -----------------------------------------------------------------
  void flush() { io.flush(); }
  void checkTransport() { io.checkTransport(); }
  void drain() { io.drain(); }

  void handleEvents() {
    canopen::NetworkEvent e;
    while (network.nextEvent(e)) {
      if (e.kind == canopen::NetworkEvent::kUnknownFrame) continue;
      const bool bad = e.kind != canopen::NetworkEvent::kBooted &&
                       e.kind != canopen::NetworkEvent::kHeartbeatBack &&
                       !(e.kind == canopen::NetworkEvent::kEmcy && e.value == 0);
      log.push(
          bad ? Level::kError : Level::kInfo, eventText(e.kind), cycle,
          e.drive >= 0 ? network.config().drives[static_cast<std::size_t>(e.drive)].node_id : -1,
          static_cast<double>(e.value));
      status_due = true;
    }
  }

  /// Receives and polls until timeout_ns passes (or `until` returns true).
  template <class Pred>
  void serviceFor(long long timeout_ns, Pred until) {
    io.serviceFor(timeout_ns, until);
    handleEvents();
  }

  void boot(const std::atomic<bool>& stop) {
    network.start(monotonicNs(), out);
    flush();
    while (!stop.load() && !network.booted())
      serviceFor(5'000'000, [&] { return network.booted(); });
    for (int k = 0; k < n; ++k) {
      const canopen::DriveReport& r = network.report(k);
      const canopen::DriveConfig& d = network.config().drives[static_cast<std::size_t>(k)];
      if (network.operational(k)) {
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
  }

  // ---- state -------------------------------------------------------------------------------
  bool driveFaulted(int k) const {
    return gate.faulted(k) || network.report(k).health != canopen::DriveHealth::kOk;
  }

  msg::DriveState driveState(int k) const {
    if (driveFaulted(k)) return msg::DRIVE_FAULT;
    switch (network.report(k).state) {
      case canopen::Cia402State::kOperationEnabled:
        return guard.tripped() ? msg::DRIVE_QUICK_STOP : msg::DRIVE_ENABLED;
      case canopen::Cia402State::kQuickStopActive:
        return msg::DRIVE_QUICK_STOP;
      case canopen::Cia402State::kFault:
      case canopen::Cia402State::kFaultReactionActive:
        return msg::DRIVE_FAULT;
      default:
        return gate.enabled() && !gate.estop() && guard.tripped() ? msg::DRIVE_QUICK_STOP
                                                                  : msg::DRIVE_DISABLED;
    }
  }

  std::uint32_t faultCode(int k) const {
    if (network.report(k).fault_code != 0) return network.report(k).fault_code;
    return gate.faulted(k) ? 0x5400U : 0U;
  }

  long long stampTime() const {
    return lockstep ? static_cast<long long>(cycle) * period_ns : monotonicNs();
  }

  void readFeedback() {
    qa_prev = qa;
    for (int k = 0; k < n; ++k) {
      const canopen::DriveFeedback& fb = network.feedback(k);
      if (fb.valid) qa(k) = fb.position;
    }
  }

  void publishJointState() {
    js.stamp().cycle(cycle);
    js.stamp().time_ns(stampTime());
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      js.position()[i] = qa(k);
      // 606Ch where it is mapped (velocity_pdo), else the backward difference of 6064h.
      js.velocity()[i] = network.config().velocity_pdo && network.feedback(k).velocity_fresh
                             ? network.feedback(k).velocity
                             : kin::wrapAngle(qa(k) - qa_prev(k)) / cfg.period;
      js.torque()[i] = network.feedback(k).torque;
      js.drive_state()[i] = driveState(k);
    }
    latency.published(cycle, monotonicNs());
    js_writer.write(js);
    command_seen_for_cycle = false;
  }

  void composeMessage() {
    char buf[200];
    int w = 0;
    for (int k = 0; k < n && w < static_cast<int>(sizeof buf) - 1; ++k) {
      if (!driveFaulted(k)) continue;
      const canopen::DriveReport& r = network.report(k);
      const canopen::DriveConfig& d = network.config().drives[static_cast<std::size_t>(k)];
      const char* what =
          gate.faulted(k) ? "marked faulted by the operator" : canopen::toString(r.health);
      int c = 0;
      if (r.health == canopen::DriveHealth::kFault) {
        c = std::snprintf(
            buf + w, sizeof buf - static_cast<std::size_t>(w), "%s%s (node %d): %s 0x%04x %s",
            w ? "; " : "", d.name.c_str(), d.node_id, what,
            static_cast<unsigned>(r.fault_code & 0xFFFFU),
            canopen::describeEmcy(static_cast<std::uint16_t>(r.fault_code & 0xFFFFU)));
      } else if (r.health == canopen::DriveHealth::kConfigFailed) {
        c = std::snprintf(buf + w, sizeof buf - static_cast<std::size_t>(w),
                          "%s%s (node %d): %s at %04xh: %s", w ? "; " : "", d.name.c_str(),
                          d.node_id, what, static_cast<unsigned>(r.sdo_index),
                          canopen::describeSdoAbort(r.sdo_abort));
      } else {
        c = std::snprintf(buf + w, sizeof buf - static_cast<std::size_t>(w), "%s%s (node %d): %s",
                          w ? "; " : "", d.name.c_str(), d.node_id, what);
      }
      if (c < 0) break;
      w = std::min(w + c, static_cast<int>(sizeof buf) - 1);
    }
    if (w == 0 && network.busState() != canopen::BusState::kErrorActive) {
      w = std::snprintf(buf, sizeof buf, "CAN %s", canopen::toString(network.busState()));
    }
    if (w == 0 && (gate.estop() || !gate.enabled())) {
      w = std::snprintf(buf, sizeof buf, "%s", gate.reason());  // why nothing runs
    }
    buf[std::min(w, 127)] = '\0';                  // string<128>
    ds.message() = static_cast<const char*>(buf);  // fixed_string<128>: no allocation
  }

  void publishStatus() {
    ds.time_ns(monotonicNs());
    ds.cycle(cycle);
    for (int k = 0; k < n; ++k) {
      ds.state()[static_cast<std::size_t>(k)] = driveState(k);
      ds.fault_code()[static_cast<std::size_t>(k)] = faultCode(k);
    }
    ds.watchdog_tripped(gate.enabled() && guard.tripped());
    ds.rejected_commands(guard.rejected() + gate.rejected());
    ds.watchdog_trips(guard.trips());
    ds.cycles(cycle);
    ds.latency_p50_us(latency.histogram().percentile(50));
    ds.latency_p99_us(latency.histogram().percentile(99));
    ds.latency_p999_us(latency.histogram().percentile(99.9));
    ds.latency_max_us(latency.histogram().max());
    ds.late_cycles(late_cycles);
    writeLastRejection(guard, ds);
    composeMessage();
    status_writer.write(ds);
  }

  // ---- DDS inputs (the sim gateway's rules) --------------------------------------------------
  bool drainCommands() {
    bool fresh = false;
    while (cmd_reader.take(cmd)) {
      bool clamped = false;
      const CommandVerdict v = guard.check(cmd, cycle, tau_next, clamped);
      if (v != CommandVerdict::kAccepted) {
        cmd_reader.countRejected();
        logRejection(log, guard.lastRejection());
        continue;
      }
      latency.received(cmd.stamp().cycle(), monotonicNs());
      commanded = true;
      if (cmd.stamp().cycle() == cycle) command_seen_for_cycle = true;
      fresh = true;
    }
    return fresh;
  }

  void pollOperator() {
    while (op_reader.take(op)) {
      const OperatorGate::Outcome o = gate.onOperator(op);
      if (o == OperatorGate::Outcome::kRejected) {
        op_reader.countRejected();
        continue;
      }
      if (o == OperatorGate::Outcome::kRepeat) continue;
      log.push(Level::kInfo, OperatorGate::describe(op.action()), cycle);
      if (o == OperatorGate::Outcome::kReset) {
        guard.resetWatchdog();
        network.reset(monotonicNs(), out);  // fault reset edges, reconfiguration
        flush();
      }
      status_due = true;
    }
  }

  void pollSupervisor() {
    if (gate.onSupervisorAlive(dds::writersAlive(sup_reader.status(), kPeerSilenceNs))) {
      status_due = true;
      log.push(Level::kError, "supervisor lost (liveliness): drives quick-stopped", cycle);
    }
    while (sup_reader.take(sup)) {
      const OperatorGate::Outcome o = gate.onSupervisorState(sup);
      if (o == OperatorGate::Outcome::kRejected) {
        sup_reader.countRejected();
      } else if (o == OperatorGate::Outcome::kApplied) {
        status_due = true;
      }
    }
  }

  // ---- one cycle
  // ---------------------------------------------------------------------------------
  canopen::DriveTarget targetFor(int k, bool tripped) const {
    using T = canopen::DriveTarget;
    if (driveFaulted(k)) return T::kDisabled;
    if (gate.estop()) return T::kQuickStop;
    if (!gate.enabled()) return T::kDisabled;
    if (tripped) {
      const canopen::Cia402State s = network.report(k).state;
      return s == canopen::Cia402State::kOperationEnabled ||
                     s == canopen::Cia402State::kQuickStopActive
                 ? T::kQuickStop
                 : T::kSwitchedOn;
    }
    return T::kEnabled;
  }

  // Sends the cycle (RPDOs + SYNC), waits for the TPDOs, publishes the next joint_state.
  void exchange(bool tripped) {
    const long long now = monotonicNs();
    const bool run = gate.enabled() && !gate.estop() && !tripped;
    for (int k = 0; k < n; ++k) {
      network.setTarget(k, targetFor(k, tripped), now);
      tau_cmd(k) = run && !driveFaulted(k) ? tau_next(k) : 0.0;
    }
    network.beginCycle(tau_cmd.data(), now, out);
    flush();
    const long long window =
        lockstep ? can.tpdo_timeout_ns : std::min<long long>(can.tpdo_timeout_ns, period_ns / 2);
    serviceFor(window, [&] { return network.cycleComplete(); });
    network.endCycle(monotonicNs());
    checkTransport();
    handleEvents();
  }

  void advance(bool fresh) {
    const bool tripped = guard.tickWatchdog(fresh);
    // Late: no valid command for the cycle, once commands have come at all (before the first
    // one the loop is not closed yet: at start-up the estimator may not have matched when the
    // first joint_state goes out).
    if (!fresh && commanded) ++late_cycles;
    if (tripped != last_tripped) {
      status_due = true;
      if (tripped && gate.enabled()) log.push(Level::kWarn, "watchdog: quick stop", cycle);
      last_tripped = tripped;
    }
    exchange(tripped);
    bool faults_now = false;
    for (int k = 0; k < n; ++k) faults_now = faults_now || driveFaulted(k);
    if (faults_now != last_faults) {
      status_due = true;
      last_faults = faults_now;
    }
    readFeedback();
    ++cycle;
    publishJointState();
    if (status_due || cycle % static_cast<std::uint64_t>(status_every) == 0) {
      publishStatus();
      status_due = false;
    }
  }

  // On the way out: disable every drive (disable voltage actuated at SYNC), then stop PDOs.
  void shutdown() {
    gate.shutDown();
    for (int i = 0; i < 3; ++i) {
      const long long now = monotonicNs();
      for (int k = 0; k < n; ++k) {
        network.setTarget(k, canopen::DriveTarget::kDisabled, now);
        tau_cmd(k) = 0.0;
      }
      network.beginCycle(tau_cmd.data(), now, out);
      flush();
      serviceFor(can.tpdo_timeout_ns, [&] { return network.cycleComplete(); });
      network.endCycle(monotonicNs());
    }
    out.push(canopen::encodeNmt(canopen::NmtCommand::kEnterPreOperational, 0));
    flush();
    handleEvents();
  }

  model::Mechanism m;
  SimGatewayConfig cfg;
  canopen::CanBusConfig can;
  bool lockstep;
  dds::Participant participant;
  dds::Writer<msg::JointState> js_writer;
  dds::Writer<msg::DriveStatus> status_writer;
  dds::Reader<msg::DriveCommand> cmd_reader;
  dds::Reader<msg::OperatorCommand> op_reader;
  dds::Reader<msg::SupervisorState> sup_reader;
  CommandGuard guard;
  LoopLatency latency;
  EventLog log{"drive-gateway"};
  canopen::DriveNetwork network;
  std::unique_ptr<canopen::CanTransport> port;
  CanCycleIo::Queue out;
  CanCycleIo io{network, out};
  int n = 0;
  msg::JointState js;
  msg::DriveStatus ds;
  msg::DriveCommand cmd;
  msg::OperatorCommand op;
  msg::SupervisorState sup;
  kin::ActuatorVector tau_next, tau_cmd, qa, qa_prev;
  OperatorGate gate{guard.limits().num_drives, guard.limits().joint};
  bool status_due = true, last_faults = false;
  bool last_tripped = true, command_seen_for_cycle = false;
  std::uint64_t late_cycles = 0, cycle = 0;
  bool commanded = false;  ///< a valid command has been accepted
  long long period_ns = 1000000, status_every = 100;
};

DriveGatewayNode::DriveGatewayNode(const model::Mechanism& m, const SimGatewayConfig& cfg,
                                   const canopen::CanBusConfig& can, const std::string& spec,
                                   const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, cfg, can, spec, args)) {}

DriveGatewayNode::~DriveGatewayNode() = default;

int DriveGatewayNode::run(const std::atomic<bool>& stop, long long max_cycles) {
  Impl& s = *impl_;
  s.boot(stop);
  if (stop.load()) return 0;
  // Cycle 0: a first exchange with the drives disabled gives the initial positions.
  s.exchange(true);
  s.readFeedback();
  s.qa_prev = s.qa;
  s.publishJointState();
  s.publishStatus();
  long long deadline = monotonicNs() + s.period_ns;
  const auto timeout_ns = static_cast<long long>(s.cfg.lockstep_timeout * 1e9);
  while (!stop.load() && (max_cycles == 0 || static_cast<long long>(s.cycle) < max_cycles)) {
    bool fresh = false;
    if (s.lockstep) {
      // SYNC when the command for this cycle is in, or after the timeout; the CAN side (heart-
      // beats both ways, EMCY) is served while waiting.
      const long long until = monotonicNs() + timeout_ns;
      while (!stop.load()) {
        fresh = s.drainCommands() || fresh;
        if (s.command_seen_for_cycle) break;
        const long long left = until - monotonicNs();
        if (left <= 0) break;
        s.cmd_reader.wait(std::chrono::nanoseconds(std::min(left, 5'000'000LL)));
        s.serviceFor(0, [] { return true; });
      }
    } else {
      while (true) {
        fresh = s.drainCommands() || fresh;
        const long long left = deadline - monotonicNs();
        if (left <= 0) break;
        if (s.command_seen_for_cycle) {
          sleepUntil(deadline);
          break;
        }
        s.cmd_reader.wait(std::chrono::nanoseconds(left));
      }
      deadline += s.period_ns;
      if (monotonicNs() - deadline > 100 * s.period_ns) deadline = monotonicNs() + s.period_ns;
    }
    s.pollOperator();
    s.pollSupervisor();
    s.advance(fresh);
  }
  s.shutdown();
  s.publishStatus();
  return 0;
}

}  // namespace pkm::svc
