#include "controller_node.hpp"

#include <stdexcept>

#include "controller_core.hpp"
#include "event_log.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/wakeup.hpp"
#include "trajectory_plan.hpp"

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
    const auto nu = m.actuated.size();
    cmd.joint().assign(m.actuated.begin(), m.actuated.end());
    cmd.torque().assign(nu, 0.0);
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
      const ControllerEstimate e{ee.valid(), Eigen::Vector2d(ee.x(), ee.y()),
                                 Eigen::Vector2d(ee.vx(), ee.vy()), ee.stamp().cycle(),
                                 ee.stamp().time_ns()};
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
      const SupervisorSample s{
          static_cast<Mode>(sup.mode()), sup.accepted_trajectory(),
          std::span<const int>(sup.active_joints().data(), sup.active_joints().size())};
      switch (core.onSupervisor(s)) {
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
    while (traj_reader.take(request)) core.onTrajectory(toRequest(request));  // event, not cycle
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
    cmd.stamp(ee.stamp());
    for (int k = 0; k < tau.size(); ++k) cmd.torque()[static_cast<std::size_t>(k)] = tau(k);
    cmd_writer.write(cmd);
    if (c.publish_status) publishStatus();
  }

  void publishStatus() {
    status.stamp(ee.stamp());
    status.mode(static_cast<msg::Mode>(core.mode()));
    status.trajectory_id(core.trajectoryId());
    status.error_x(core.lastError().x());
    status.error_y(core.lastError().y());
    status.rms_error(core.rmsError());
    status.max_error(core.maxError());
    status.cycles(core.cycles());
    status.saturated_cycles(core.saturatedCycles());
    status.rejected_inputs(core.rejectedInputs());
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
