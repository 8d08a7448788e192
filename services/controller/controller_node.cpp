#include "controller_node.hpp"

#include <stdexcept>

#include "controller_core.hpp"
#include "event_log.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/convert.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/wakeup.hpp"

namespace pkm::svc {

namespace {

// The longest the thread sleeps without a sample: how soon it sees a stop request and
// re-checks the supervisor's liveliness.
constexpr std::chrono::milliseconds kIdleSlice{100};

ctl::ControllerKind controllerKind(const std::string& name) {
  try {
    return ctl::parseControllerKind(name);
  } catch (const std::invalid_argument&) {
    throw std::runtime_error("--controller: '" + name +
                             "' is not computed-torque, kinematic or pd");
  }
}

}  // namespace

struct ControllerNode::Impl {
  Impl(const model::Mechanism& m, const std::string& config_path, const std::string& kind_name,
       const ServiceArgs& args)
      : core(m, controllerKind(kind_name), ctl::loadControllerConfig(config_path, m)),
        participant(participantOptions(args, "pkm-controller")),
        ee_reader(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "reader", args.lockstep), wakeOnData()),
        traj_reader(participant, dds::kTrajectoryTopic, "trajectory_reader", wakeOnData()),
        sup_reader(participant, dds::kSupervisorStateTopic, "supervisor_state_reader",
                   wakeOnData()),
        cmd_writer(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "writer", args.lockstep)),
        status_writer(participant, dds::kControllerStatusTopic, "controller_status_writer") {
    dds::sizeFor(std::span<const int>(m.actuated.data(), m.actuated.size()), cmd);
    ee.theta().reserve(kin::kMaxJoints);
    ee.theta_dot().reserve(kin::kMaxJoints);
    sup.active_joints().reserve(kin::kMaxJoints);
  }

  dds::EndpointCallbacks wakeOnData() {
    dds::EndpointCallbacks c;
    c.wakeup = &wake;
    return c;
  }

  // Everything pending: supervisor states and trajectories (events), then one cycle per
  // usable ee_state, with the supervisor's newest state applied before each.
  void drain() {
    pollSupervisor();
    pollTrajectories();
    while (ee_reader.take(ee)) {
      const ControllerEstimate e = dds::controllerEstimate(ee);
      if (!core.accept(e)) {
        ee_reader.countRejected();
        continue;  // no command for an unusable estimate: the gateway's watchdog takes over
      }
      pollSupervisor();
      cycleOnce(e);
    }
  }

  void pollSupervisor() {
    // Alive by its liveliness or its recent samples (dds::writersAlive), not by the last mode
    // it sent.
    core.supervisorAlive(
        dds::heartbeatAlive(sup_reader.status(), kPeerSilenceNs, kSupervisorHeartbeatSilenceNs));
    while (sup_reader.take(sup)) {
      switch (core.onSupervisor(dds::supervisorSample(sup))) {
        case SupervisorUpdate::kRejected:
          sup_reader.countRejected();
          break;
        case SupervisorUpdate::kActuationChanged:
          log.push(Level::kWarn, "actuation changed (degraded mode)", core.cycles(),
                   static_cast<double>(core.activeJoints().size()));
          break;
        case SupervisorUpdate::kOk:
          break;
      }
    }
  }

  void pollTrajectories() {
    while (traj_reader.take(request))
      core.onTrajectory(dds::trajectoryRequest(request));  // event, not cycle
  }

  void cycleOnce(const ControllerEstimate& e) {
    const std::uint64_t cycle = core.cycles();
    const ControllerCycle c = core.cycle(e, tau);
    if (c.malformed_plan) {
      log.push(Level::kError, "accepted trajectory is malformed", cycle, core.acceptedId());
    }
    if (c.no_torque) {
      log.push(Level::kWarn, "controller produced no torque", cycle, static_cast<double>(c.status));
    }
    const Stamp stamp{e.cycle, e.time_ns};
    dds::toMsg(stamp, tau, cmd);
    cmd_writer.write(cmd);
    if (c.publish_status) publishStatus(stamp);
  }

  void publishStatus(const Stamp& stamp) {
    ControllerStatusOut out;
    out.stamp = stamp;
    out.mode = core.mode();
    out.trajectory_id = core.trajectoryId();
    out.error_x = core.lastError().x();
    out.error_y = core.lastError().y();
    out.rms_error = core.rmsError();
    out.max_error = core.maxError();
    out.cycles = core.cycles();
    out.saturated_cycles = core.saturatedCycles();
    out.rejected_inputs = core.rejectedInputs();
    dds::toMsg(out, status);
    status_writer.write(status);
  }

  ControllerCore core;
  dds::Wakeup wake;  // before the readers that post to it, so it outlives them
  dds::Participant participant;
  dds::Reader<msg::EndEffectorState> ee_reader;
  dds::Reader<msg::Trajectory> traj_reader;
  dds::Reader<msg::SupervisorState> sup_reader;
  dds::Writer<msg::DriveCommand> cmd_writer;
  dds::Writer<msg::ControllerStatus> status_writer;
  EventLog log{"controller"};
  msg::EndEffectorState ee;
  msg::Trajectory request;
  msg::SupervisorState sup;
  msg::DriveCommand cmd;
  msg::ControllerStatus status;
  kin::ActuatorVector tau;
};

ControllerNode::ControllerNode(const model::Mechanism& m, const std::string& config_path,
                               const std::string& controller, const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, config_path, controller, args)) {}

ControllerNode::~ControllerNode() = default;

int ControllerNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  while (!stop.load()) {
    const std::uint32_t seen = s.wake.epoch();  // before the drain: a later sample moves it
    s.drain();
    s.wake.waitFor(seen, kIdleSlice);  // wakes on the next ee_state, supervisor_state, trajectory
  }
  return 0;
}

}  // namespace pkm::svc
