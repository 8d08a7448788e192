#include "sim_gateway_node.hpp"

#include <cmath>
#include <ctime>

#include <spdlog/spdlog.h>

#include "event_log.hpp"
#include "operator_gate.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/model/yaml_field.hpp"

namespace pkm::svc {

SimGatewayConfig loadSimGatewayConfig(const std::string& path) {
  const std::string text = model::readConfigFile(path);
  const model::Field root = model::Field::root(&path, model::parseYaml(text, path));
  SimGatewayConfig c;
  const model::Field g = root.child("gateway");
  if (!g.defined()) return c;
  g.rejectUnknownKeys({"period", "substeps", "watchdog_cycles", "stale_cycles", "reject_factor",
                       "lockstep_timeout", "initial", "status_period", "encoder_noise", "seed"});
  if (auto f = g.child("period"); f.defined()) c.period = f.positive();
  if (auto f = g.child("substeps"); f.defined()) {
    c.substeps = f.integer();
    if (c.substeps < 1 || c.substeps > 100) f.fail("must be 1..100");
  }
  if (auto f = g.child("watchdog_cycles"); f.defined()) {
    c.watchdog_cycles = f.integer();
    if (c.watchdog_cycles < 1) f.fail("must be at least 1");
  }
  if (auto f = g.child("stale_cycles"); f.defined()) {
    c.stale_cycles = f.integer();
    if (c.stale_cycles < 1) f.fail("must be at least 1");
  }
  if (auto f = g.child("reject_factor"); f.defined()) {
    c.reject_factor = f.positive();
    if (c.reject_factor < 1.0) f.fail("must be at least 1 (1: reject anything above the limit)");
  }
  if (auto f = g.child("lockstep_timeout"); f.defined()) c.lockstep_timeout = f.positive();
  if (auto f = g.child("initial"); f.defined()) c.initial = f.vector2();
  if (auto f = g.child("status_period"); f.defined()) c.status_period = f.positive();
  if (auto f = g.child("encoder_noise"); f.defined()) c.encoder_noise = f.nonNegative();
  if (auto f = g.child("seed"); f.defined()) c.seed = static_cast<unsigned>(f.integer());
  return c;
}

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

}  // namespace

struct SimGatewayNode::Impl {
  Impl(const model::Mechanism& mech, const SimGatewayConfig& c, const ServiceArgs& args)
      : m(mech),
        cfg(c),
        lockstep(args.lockstep),
        participant(participantOptions(args, "pkm-sim-gateway")),
        js_writer(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "writer", lockstep)),
        status_writer(participant, dds::kDriveStatusTopic, "drive_status_writer"),
        cmd_reader(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "reader", lockstep)),
        op_reader(participant, dds::kOperatorCommandTopic, "operator_command_reader"),
        sup_reader(participant, dds::kSupervisorStateTopic, "supervisor_state_reader"),
        guard(limitsFrom(mech, c)) {
    sim::PlantOptions po;
    po.period = cfg.period;
    po.substeps = cfg.substeps;
    po.encoders.noise_stddev = cfg.encoder_noise;
    po.encoders.seed = cfg.seed;
    plant.configure(m, po);
    if (plant.reset(cfg.initial, Eigen::Vector2d::Zero()) != kin::Status::kOk) {
      throw std::runtime_error("gateway.initial (" + std::to_string(cfg.initial.x()) + ", " +
                               std::to_string(cfg.initial.y()) +
                               ") is not a regular point of the configured branch");
    }
    n = guard.limits().num_drives;
    tau_applied.setZero(n);
    tau_next.setZero(n);
    plant.readEncoders(qa);
    qa_prev = qa;
    // Preallocate every sample's sequences (no allocation in the loop).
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
    period_ns = static_cast<long long>(std::llround(cfg.period * 1e9));
    status_every = std::max<long long>(1, std::llround(cfg.status_period / cfg.period));
  }

  msg::DriveState driveState(int k) const {
    if (gate.faulted(k) || plant_fault) return msg::DRIVE_FAULT;
    if (gate.estop() || !gate.enabled()) return msg::DRIVE_DISABLED;
    if (guard.tripped()) return msg::DRIVE_QUICK_STOP;
    return msg::DRIVE_ENABLED;
  }

  long long stampTime() const {
    return lockstep ? static_cast<long long>(cycle) * period_ns : monotonicNs();
  }

  void publishJointState() {
    js.stamp().cycle(cycle);
    js.stamp().time_ns(stampTime());
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      js.position()[i] = qa(k);
      js.velocity()[i] = kin::wrapAngle(qa(k) - qa_prev(k)) / cfg.period;
      js.torque()[i] = tau_applied(k);
      js.drive_state()[i] = driveState(k);
    }
    latency.published(cycle, monotonicNs());
    js_writer.write(js);
    command_seen_for_cycle = false;
  }

  void publishStatus() {
    ds.time_ns(monotonicNs());
    ds.cycle(cycle);
    for (int k = 0; k < n; ++k) {
      ds.state()[static_cast<std::size_t>(k)] = driveState(k);
      ds.fault_code()[static_cast<std::size_t>(k)] =
          gate.faulted(k) ? 0x5400u : (plant_fault ? 0x6100u : 0u);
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
    ds.message(reason);
    status_writer.write(ds);
  }

  // Takes every pending command; returns true when one for the current cycle was accepted.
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
      last_accept_cycle = cycle;
      last_command_cycle = cmd.stamp().cycle();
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
        plant_fault = false;
        guard.resetWatchdog();
      }
      reason = gate.reason();
      status_due = true;
    }
  }

  void pollSupervisor() {
    if (gate.onSupervisorAlive(dds::writersAlive(sup_reader.status(), kPeerSilenceNs))) {
      reason = gate.reason();
      status_due = true;
      log.push(Level::kError, reason, cycle);
    }
    while (sup_reader.take(sup)) {
      const OperatorGate::Outcome o = gate.onSupervisorState(sup);
      if (o == OperatorGate::Outcome::kRejected) {
        sup_reader.countRejected();
      } else if (o == OperatorGate::Outcome::kApplied) {
        reason = gate.reason();
        status_due = true;
      }
    }
  }

  // Ends cycle k: torque selection, publish cycle k+1, then the plant step over it.
  void advance(bool fresh) {
    const bool tripped = guard.tickWatchdog(fresh);
    // Late: no valid command for the cycle, once commands have come at all (before the first
    // one the loop is not closed yet: at start-up the estimator may not have matched when the
    // first joint_state goes out).
    if (!fresh && commanded) ++late_cycles;
    // The command from cycle k is applied from cycle k+1 on. The plant has already been
    // stepped over cycle k (stepPlant(), right after the last publish); latch the new command
    // (or zero) for the next period.
    const bool run = gate.enabled() && !gate.estop() && !plant_fault && !tripped;
    for (int k = 0; k < n; ++k) {
      tau_applied(k) = (run && !gate.faulted(k)) ? tau_next(k) : 0.0;
    }
    if (tripped != last_tripped) {
      status_due = true;
      if (tripped && gate.enabled()) {
        reason = "watchdog: no valid command, zero torque";
        // The gateway's own count: cycles since it last accepted a command (the zero torque
        // latched now applies from the next cycle on).
        log.push(Level::kWarn,
                 "watchdog: zero torque from the next cycle (cycles since the last valid "
                 "command, since its cycle)",
                 cycle, static_cast<double>(cycle - last_accept_cycle),
                 static_cast<double>(cycle - last_command_cycle));
      }
      last_tripped = tripped;
    }
    qa_prev = qa;
    plant.readEncoders(qa);
    ++cycle;
    publishJointState();
    if (status_due || cycle % static_cast<std::uint64_t>(status_every) == 0) {
      publishStatus();
      status_due = false;
    }
    stepPlant();
  }

  // Integrates the period that has just begun with the torque latched for it. It depends on
  // nothing the next command can change, so it runs after joint_state is out, while the
  // estimator and controller work, not between the deadline and the publish.
  void stepPlant() {
    const kin::Status st = plant.step(tau_applied);
    if (st != kin::Status::kOk && !plant_fault) {
      plant_fault = true;
      status_due = true;
      log.push(Level::kError, "plant step failed; drives faulted", cycle, static_cast<double>(st));
    }
  }

  model::Mechanism m;
  SimGatewayConfig cfg;
  bool lockstep;
  dds::Participant participant;
  dds::Writer<msg::JointState> js_writer;
  dds::Writer<msg::DriveStatus> status_writer;
  dds::Reader<msg::DriveCommand> cmd_reader;
  dds::Reader<msg::OperatorCommand> op_reader;
  dds::Reader<msg::SupervisorState> sup_reader;
  sim::Plant plant;
  CommandGuard guard;
  LoopLatency latency;
  EventLog log{"sim-gateway"};
  int n = 0;
  msg::JointState js;
  msg::DriveStatus ds;
  msg::DriveCommand cmd;
  msg::OperatorCommand op;
  msg::SupervisorState sup;
  kin::ActuatorVector tau_applied, tau_next, qa, qa_prev;
  OperatorGate gate{guard.limits().num_drives, guard.limits().joint};
  bool plant_fault = false, status_due = true;
  bool last_tripped = true, command_seen_for_cycle = false;
  std::uint64_t last_command_cycle = 0;  ///< of the newest accepted command
  std::uint64_t last_accept_cycle = 0;   ///< the gateway's cycle when it accepted one
  bool commanded = false;                ///< a valid command has been accepted
  const char* reason = "disabled";
  std::uint64_t late_cycles = 0, cycle = 0;
  long long period_ns = 1000000, status_every = 100;
};

SimGatewayNode::SimGatewayNode(const model::Mechanism& m, const SimGatewayConfig& cfg,
                               const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, cfg, args)) {}

SimGatewayNode::~SimGatewayNode() = default;

int SimGatewayNode::run(const std::atomic<bool>& stop, long long max_cycles) {
  Impl& s = *impl_;
  s.publishJointState();
  s.publishStatus();
  s.stepPlant();
  long long deadline = monotonicNs() + s.period_ns;
  const auto timeout_ns = static_cast<long long>(s.cfg.lockstep_timeout * 1e9);
  while (!stop.load() && (max_cycles == 0 || static_cast<long long>(s.cycle) < max_cycles)) {
    bool fresh = false;
    if (s.lockstep) {
      // Advance when the command for this cycle is in, or after the timeout.
      const long long until = monotonicNs() + timeout_ns;
      while (!stop.load()) {
        fresh = s.drainCommands() || fresh;
        if (s.command_seen_for_cycle) break;
        const long long left = until - monotonicNs();
        if (left <= 0) {
          s.log.push(Level::kWarn, "lock-step: no command for the cycle within the timeout",
                     s.cycle, static_cast<double>(s.last_command_cycle));
          break;
        }
        s.cmd_reader.wait(std::chrono::nanoseconds(std::min(left, 50'000'000LL)));
      }
    } else {
      // Take commands as they come until the cycle's absolute deadline.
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
      // A machine that fell far behind (e.g. a debugger stop) restarts the schedule.
      if (monotonicNs() - deadline > 100 * s.period_ns) deadline = monotonicNs() + s.period_ns;
    }
    s.pollOperator();
    s.pollSupervisor();
    s.advance(fresh);
  }
  s.tau_applied.setZero();
  s.publishStatus();
  return 0;
}

}  // namespace pkm::svc
