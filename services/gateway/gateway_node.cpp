#include "gateway_node.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <span>
#include <stdexcept>

#include "event_log.hpp"
#include "gateway_safety.hpp"
#include "operator_gate.hpp"
#include "pkm/dds/convert.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/kinematics/geometry.hpp"

namespace pkm::svc {

SafetyLimits gatewayLimits(const model::Mechanism& m, const GatewayConfig& cfg) {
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

namespace {

void sleepUntil(long long deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// How long lock-step waits on the command reader before the backend is served again.
constexpr long long kLockstepSliceNs = 5'000'000LL;

}  // namespace

struct GatewayNode::Impl {
  Impl(const GatewayIdentity& id, const model::Mechanism& m, const GatewayConfig& c,
       const ServiceArgs& args, std::unique_ptr<GatewayBackend> b)
      : cfg(c),
        lockstep(args.lockstep),
        guard(gatewayLimits(m, c)),
        backend(std::move(b)),
        log(id.log),
        participant(participantOptions(args, id.service)),
        js_writer(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "writer", lockstep)),
        status_writer(participant, dds::kDriveStatusTopic, "drive_status_writer"),
        cmd_reader(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "reader", lockstep)),
        op_reader(participant, dds::kOperatorCommandTopic, "operator_command_reader"),
        sup_reader(participant, dds::kSupervisorStateTopic, "supervisor_state_reader") {
    n = guard.limits().num_drives;
    tau_next.setZero(n);
    tau_cmd.setZero(n);
    fb.position.setZero(n);
    fb.velocity.setZero(n);
    fb.torque.setZero(n);
    qa_prev.setZero(n);
    velocity.setZero(n);
    // Preallocate every sample's sequences (no allocation in the loop).
    const std::span<const int> joints(guard.limits().joint.data(), static_cast<std::size_t>(n));
    dds::sizeFor(joints, js);
    dds::sizeFor(joints, ds);
    cmd.joint().reserve(kin::kMaxJoints);
    cmd.torque().reserve(kin::kMaxJoints);
    period_ns = static_cast<long long>(std::llround(cfg.period * 1e9));
    status_every = std::max<long long>(1, std::llround(cfg.status_period / cfg.period));
  }

  bool faulted(int k) const { return gate.faulted(k) || backend->faulted(k); }

  long long stampTime() const {
    return lockstep ? static_cast<long long>(cycle) * period_ns : monotonicNs();
  }

  void publishJointState() {
    const bool tripped = guard.tripped();
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      velocity(k) = fb.velocity_measured[i]
                        ? fb.velocity(k)
                        : kin::wrapAngle(fb.position(k) - qa_prev(k)) / cfg.period;
      states[i] = backend->driveState(k, gate, tripped);
    }
    const auto nn = static_cast<std::size_t>(n);
    dds::toMsg(
        JointStateOut{Stamp{cycle, stampTime()}, std::span<const double>(fb.position.data(), nn),
                      std::span<const double>(velocity.data(), nn),
                      std::span<const double>(fb.torque.data(), nn),
                      std::span<const DriveState>(states.data(), nn)},
        js);
    latency.published(cycle, monotonicNs());
    js_writer.write(js);
    command_seen_for_cycle = false;
  }

  void publishStatus() {
    const bool tripped = guard.tripped();
    for (int k = 0; k < n; ++k) {
      states[static_cast<std::size_t>(k)] = backend->driveState(k, gate, tripped);
      fault_codes[static_cast<std::size_t>(k)] = backend->faultCode(k, gate);
    }
    const auto nn = static_cast<std::size_t>(n);
    DriveStatusOut out;
    out.time_ns = monotonicNs();
    out.cycle = cycle;
    out.state = std::span<const DriveState>(states.data(), nn);
    out.fault_code = std::span<const std::uint32_t>(fault_codes.data(), nn);
    out.watchdog_tripped = gate.enabled() && tripped;
    out.rejected_commands = guard.rejected() + gate.rejected();
    out.watchdog_trips = guard.trips();
    out.cycles = cycle;
    out.latency_p50_us = latency.histogram().percentile(50);
    out.latency_p99_us = latency.histogram().percentile(99);
    out.latency_p999_us = latency.histogram().percentile(99.9);
    out.latency_max_us = latency.histogram().max();
    out.late_cycles = late_cycles;
    out.message = backend->statusMessage(gate, reason);
    const Rejection& r = guard.lastRejection();
    out.last_rejection = r.verdict == CommandVerdict::kAccepted ? "" : toString(r.verdict);
    out.last_rejected_command_cycle = r.command_cycle;
    out.last_rejection_cycle = r.at_cycle;
    out.last_command_cycle = last_command_cycle;
    dds::toMsg(out, ds);
    status_writer.write(ds);
  }

  // Takes every pending command; returns true when one was accepted.
  bool drainCommands() {
    bool fresh = false;
    while (cmd_reader.take(cmd)) {
      bool clamped = false;
      const DriveCommandView c = dds::driveCommand(cmd);
      const CommandVerdict v = guard.check(c, cycle, tau_next, clamped);
      if (v != CommandVerdict::kAccepted) {
        cmd_reader.countRejected();
        logRejection(log, guard.lastRejection());
        continue;
      }
      latency.received(c.stamp.cycle, monotonicNs());
      commanded = true;
      last_accept_cycle = cycle;
      last_command_cycle = c.stamp.cycle;
      if (c.stamp.cycle == cycle) command_seen_for_cycle = true;
      fresh = true;
    }
    return fresh;
  }

  void pollOperator() {
    while (op_reader.take(op)) {
      const OperatorCommandSample o_cmd = dds::operatorCommand(op);
      const OperatorGate::Outcome o = gate.onOperator(o_cmd);
      if (o == OperatorGate::Outcome::kRejected) {
        op_reader.countRejected();
        continue;
      }
      if (o == OperatorGate::Outcome::kRepeat) continue;
      log.push(Level::kInfo, OperatorGate::describe(o_cmd.action), cycle);
      if (o == OperatorGate::Outcome::kReset) {
        guard.resetWatchdog();
        backend->reset(ctx);
      }
      reason = gate.reason();
      status_due = true;
    }
  }

  void pollSupervisor() {
    if (gate.onSupervisorAlive(dds::heartbeatAlive(sup_reader.status(), kPeerSilenceNs,
                                                   kSupervisorHeartbeatSilenceNs))) {
      reason = gate.reason();
      status_due = true;
      log.push(Level::kError, reason, cycle);
    }
    while (sup_reader.take(sup)) {
      const OperatorGate::Outcome o = gate.onSupervisorState(dds::supervisorSample(sup).mode);
      if (o == OperatorGate::Outcome::kRejected) {
        sup_reader.countRejected();
      } else if (o == OperatorGate::Outcome::kApplied) {
        reason = gate.reason();
        status_due = true;
      }
    }
  }

  // The cycle's torque to the backend: zero unless enabled, not latched, the watchdog quiet and
  // the drive not faulted.
  void write(bool tripped) {
    const bool run = gate.enabled() && !gate.estop() && !tripped;
    for (int k = 0; k < n; ++k) tau_cmd(k) = run && !faulted(k) ? tau_next(k) : 0.0;
    backend->write(GatewayCommand{gate, tripped, tau_cmd}, ctx);
  }

  void read() {
    qa_prev = fb.position;
    backend->read(fb);
  }

  // Ends cycle k: the watchdog, the torque for cycle k+1 to the backend, joint_state k+1.
  void advance(bool fresh) {
    const bool tripped = guard.tickWatchdog(fresh);
    // Late: no valid command for the cycle, once commands have come at all (before the first
    // one the loop is not closed yet: at start-up the estimator may not have matched when the
    // first joint_state goes out).
    if (!fresh && commanded) ++late_cycles;
    if (tripped != last_tripped) {
      status_due = true;
      if (tripped && gate.enabled()) {
        reason = backend->watchdogReason();
        // The gateway's own count: cycles since it last accepted a command, and since that
        // command's cycle (what it applies now applies from the next cycle on).
        log.push(Level::kWarn, backend->watchdogLogText(), cycle,
                 static_cast<double>(cycle - last_accept_cycle),
                 static_cast<double>(cycle - last_command_cycle));
      }
      last_tripped = tripped;
    }
    write(tripped);
    bool faults_now = false;
    for (int k = 0; k < n; ++k) faults_now = faults_now || faulted(k);
    if (faults_now != last_faults) {
      status_due = true;
      last_faults = faults_now;
    }
    read();
    ++cycle;
    publishJointState();
    if (status_due || cycle % static_cast<std::uint64_t>(status_every) == 0) {
      publishStatus();
      status_due = false;
    }
    backend->afterPublish(ctx);
  }

  // Waits for the cycle's command: lock-step until it is in (or the timeout), real time until
  // the deadline. Returns whether a valid command was accepted.
  bool awaitCommand(const std::atomic<bool>& stop, long long& deadline) {
    bool fresh = false;
    if (lockstep) {
      const long long until = monotonicNs() + lockstep_timeout_ns;
      while (!stop.load()) {
        fresh = drainCommands() || fresh;
        if (command_seen_for_cycle) break;
        const long long left = until - monotonicNs();
        if (left <= 0) {
          log.push(Level::kWarn, "lock-step: no command for the cycle within the timeout", cycle,
                   static_cast<double>(last_command_cycle));
          break;
        }
        cmd_reader.wait(std::chrono::nanoseconds(std::min(left, kLockstepSliceNs)));
        backend->serviceIdle(ctx);
      }
      return fresh;
    }
    while (true) {
      fresh = drainCommands() || fresh;
      const long long left = deadline - monotonicNs();
      if (left <= 0) break;
      if (command_seen_for_cycle) {
        sleepUntil(deadline);
        break;
      }
      cmd_reader.wait(std::chrono::nanoseconds(left));
    }
    deadline += period_ns;
    // A machine that fell far behind (e.g. a debugger stop) restarts the schedule.
    if (monotonicNs() - deadline > 100 * period_ns) deadline = monotonicNs() + period_ns;
    return fresh;
  }

  GatewayConfig cfg;
  bool lockstep;
  CommandGuard guard;
  std::unique_ptr<GatewayBackend> backend;
  EventLog log;
  dds::Participant participant;
  dds::Writer<msg::JointState> js_writer;
  dds::Writer<msg::DriveStatus> status_writer;
  dds::Reader<msg::DriveCommand> cmd_reader;
  dds::Reader<msg::OperatorCommand> op_reader;
  dds::Reader<msg::SupervisorState> sup_reader;
  LoopLatency latency;
  int n = 0;
  msg::JointState js;
  msg::DriveStatus ds;
  msg::DriveCommand cmd;
  msg::OperatorCommand op;
  msg::SupervisorState sup;
  kin::ActuatorVector tau_next, tau_cmd, qa_prev, velocity;
  std::array<DriveState, kin::kMaxJoints> states{};
  std::array<std::uint32_t, kin::kMaxJoints> fault_codes{};
  GatewayFeedback fb;
  OperatorGate gate{guard.limits().num_drives, guard.limits().joint};
  bool status_due = true, last_faults = false;
  bool last_tripped = true, command_seen_for_cycle = false;
  std::uint64_t last_command_cycle = 0;  ///< of the newest accepted command
  std::uint64_t last_accept_cycle = 0;   ///< the gateway's cycle when it accepted one
  bool commanded = false;                ///< a valid command has been accepted
  const char* reason = "disabled";
  std::uint64_t late_cycles = 0, cycle = 0;
  long long period_ns = 1000000, status_every = 100;
  long long lockstep_timeout_ns = static_cast<long long>(cfg.lockstep_timeout * 1e9);
  GatewayContext ctx{log, cycle, status_due};
};

GatewayNode::GatewayNode(const GatewayIdentity& id, const model::Mechanism& m,
                         const GatewayConfig& cfg, const ServiceArgs& args,
                         std::unique_ptr<GatewayBackend> backend)
    : impl_(std::make_unique<Impl>(id, m, cfg, args, std::move(backend))) {}

GatewayNode::~GatewayNode() = default;

int GatewayNode::run(const std::atomic<bool>& stop, long long max_cycles) {
  Impl& s = *impl_;
  if (!s.backend->start(stop, s.ctx) || stop.load()) return 0;
  // Cycle 0: an exchange with the drives disabled gives the initial positions.
  s.write(true);
  s.read();
  s.qa_prev = s.fb.position;
  s.publishJointState();
  s.publishStatus();
  s.backend->afterPublish(s.ctx);
  long long deadline = monotonicNs() + s.period_ns;
  while (!stop.load() && (max_cycles == 0 || static_cast<long long>(s.cycle) < max_cycles)) {
    const bool fresh = s.awaitCommand(stop, deadline);
    // A stop asked for (SIGINT / SIGTERM): the peers are stopping too (pkm launch signals them
    // together), so their going is no fault; the drives are disabled below, not latched.
    if (stop.load()) break;
    s.pollOperator();
    s.pollSupervisor();
    s.advance(fresh);
  }
  s.gate.shutDown();
  s.reason = s.gate.reason();
  s.backend->shutdown(s.ctx);
  s.publishStatus();
  return 0;
}

}  // namespace pkm::svc
