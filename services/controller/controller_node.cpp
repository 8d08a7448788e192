#include "controller_node.hpp"

#include <cmath>
#include <map>
#include <optional>

#include "event_log.hpp"
#include "pkm/control/computed_torque_controller.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/control/kinematic_controller.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/dds/endpoint.hpp"
#include "trajectory_plan.hpp"

namespace pkm::svc {

namespace {

// Everything one actuation needs, built at start-up for the full set of drives and for each
// set with one drive lost (degraded mode), so that switching allocates nothing.
struct Actuation {
  Actuation(const model::Mechanism& m, const ctl::ControllerConfig& cfg)
      : geometry(kin::Geometry::fromMechanism(m)),
        computed_torque(m, cfg.computed_torque),
        kinematic(cfg.kinematic),
        distributor(ctl::TorqueDistributor::driveLimits(m), cfg.preload) {}
  kin::Geometry geometry;
  ctl::ComputedTorqueController computed_torque;
  ctl::KinematicController kinematic;
  ctl::TorqueDistributor distributor;
};

}  // namespace

struct ControllerNode::Impl {
  Impl(const model::Mechanism& mech, const std::string& config_path, const std::string& kind_name,
       const ServiceArgs& args)
      : m(mech),
        cfg(ctl::loadControllerConfig(config_path, mech)),
        participant(participantOptions(args, "pkm-controller")),
        ee_reader(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "reader", args.lockstep)),
        traj_reader(participant, dds::kTrajectoryTopic, "trajectory_reader"),
        sup_reader(participant, dds::kSupervisorStateTopic, "supervisor_state_reader"),
        cmd_writer(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "writer", args.lockstep)),
        status_writer(participant, dds::kControllerStatusTopic, "controller_status_writer") {
    if (kind_name == "computed-torque") {
      kind = ctl::ControllerKind::kComputedTorque;
    } else if (kind_name == "kinematic") {
      kind = ctl::ControllerKind::kKinematic;
    } else {
      throw std::runtime_error("--controller: '" + kind_name +
                               "' is not computed-torque or kinematic");
    }
    actuations.emplace(m.actuated, std::make_unique<Actuation>(m, cfg));
    if (m.actuated.size() > 2) {
      for (std::size_t lost = 0; lost < m.actuated.size(); ++lost) {
        model::Mechanism d = m;
        d.actuated.erase(d.actuated.begin() + static_cast<long>(lost));
        d.drives.clear();
        for (const auto& drive : m.drives) {
          if (drive.joint != m.actuated[lost]) d.drives.push_back(drive);
        }
        actuations.emplace(d.actuated, std::make_unique<Actuation>(d, cfg));
      }
    }
    active = actuations.at(m.actuated).get();
    active_joints = m.actuated;
    nu = static_cast<int>(m.actuated.size());
    cmd.joint().assign(m.actuated.begin(), m.actuated.end());
    cmd.torque().assign(static_cast<std::size_t>(nu), 0.0);
    ee.theta().reserve(kin::kMaxJoints);
    ee.theta_dot().reserve(kin::kMaxJoints);
    sup.active_joints().reserve(kin::kMaxJoints);
  }

  bool eeUsable() const {
    return ee.valid() && std::isfinite(ee.x()) && std::isfinite(ee.y()) && std::isfinite(ee.vx()) &&
           std::isfinite(ee.vy());
  }

  void pollSupervisor() {
    // Without a live supervisor nothing moves: alive by its liveliness or its recent samples
    // (dds::writersAlive), not by the last mode it sent.
    if (have_supervisor && !dds::writersAlive(sup_reader.status(), kPeerSilenceNs)) {
      mode = msg::MODE_ESTOP;
    }
    while (sup_reader.take(sup)) {
      if (static_cast<std::uint32_t>(sup.mode()) > static_cast<std::uint32_t>(msg::MODE_FAULT)) {
        sup_reader.countRejected();
        continue;
      }
      have_supervisor = true;
      const msg::Mode previous = mode;
      mode = sup.mode();
      accepted_id = sup.accepted_trajectory();
      std::vector<int> joints(sup.active_joints().begin(), sup.active_joints().end());
      if (!joints.empty() && joints != active_joints) {
        auto it = actuations.find(joints);
        if (it != actuations.end()) {
          active = it->second.get();
          active_joints = joints;
          log.push(Level::kWarn, "actuation changed (degraded mode)", cycle,
                   static_cast<double>(joints.size()));
        }
      }
      if (mode == msg::MODE_HOLD && previous != msg::MODE_HOLD) holdHere();
    }
  }

  void pollTrajectories() {
    while (traj_reader.take(request)) requests[request.id()] = request;  // event, not cycle
    if (requests.size() > 16) requests.erase(requests.begin());
  }

  void holdHere() {
    plan.reset();
    hold_point = X_now;
  }

  // Starts the accepted plan (an event; the plan's construction may allocate).
  void maybeStartPlan(long long stamp_ns) {
    if (accepted_id == 0 || accepted_id == running_id) return;
    auto it = requests.find(accepted_id);
    if (it == requests.end()) return;
    try {
      plan = makePlan(it->second, X_now);
      running_id = accepted_id;
      plan_t0_ns = stamp_ns;
      sum_sq = 0.0;
      max_err = 0.0;
      err_count = 0;
    } catch (const std::exception&) {
      running_id = accepted_id;  // the supervisor should not have accepted it; stay holding
      log.push(Level::kError, "accepted trajectory is malformed", cycle, accepted_id);
    }
  }

  void cycleOnce() {
    X_now = Eigen::Vector2d(ee.x(), ee.y());
    const Eigen::Vector2d Xd(ee.vx(), ee.vy());
    if (!started) {
      hold_point = X_now;
      started = true;
    }
    const bool zero = !have_supervisor || mode == msg::MODE_ESTOP || mode == msg::MODE_FAULT ||
                      mode == msg::MODE_INIT;
    if (!zero && mode != msg::MODE_HOLD) maybeStartPlan(ee.stamp().time_ns());
    ctl::TrajectorySample ref;
    ref.p = hold_point;
    double t = 0.0;
    if (plan && mode != msg::MODE_HOLD) {
      t = static_cast<double>(ee.stamp().time_ns() - plan_t0_ns) * 1e-9;
      plan->sample(t, ref);
      if (t > plan->duration()) {  // finished: hold its end
        hold_point = ref.p;
        plan.reset();
        finished_id = running_id;
      }
    }
    ctl::Status st = ctl::Status::kOk;
    if (zero) {
      tau.setZero(nu);
    } else {
      st = ctl::exactState(active->geometry, X_now, Xd, state);
      if (st == ctl::Status::kOk) {
        st = kind == ctl::ControllerKind::kComputedTorque
                 ? active->computed_torque.compute(state, ref, tau_motion)
                 : active->kinematic.compute(state, ref, tau_motion);
      }
      if (ctl::producedTorque(st)) {
        const ctl::DistributionResult d =
            active->distributor.distribute(state.GT, state.G_tilde, tau_motion, tau_active);
        if (d.status == ctl::Status::kSaturated) ++saturated;
        // Map the active drives' torques onto the full set (a lost drive gets zero).
        tau.setZero(nu);
        for (int k = 0, a = 0; k < nu; ++k) {
          if (a < static_cast<int>(active_joints.size()) &&
              m.actuated[static_cast<std::size_t>(k)] ==
                  active_joints[static_cast<std::size_t>(a)]) {
            tau(k) = tau_active(a++);
          }
        }
      } else {
        tau.setZero(nu);
        log.push(Level::kWarn, "controller produced no torque", cycle, static_cast<double>(st));
      }
      const double err = (ref.p - X_now).norm();
      if (plan && t >= plan->approach_time) {  // the tracking figures cover the motion only
        sum_sq += err * err;
        ++err_count;
        max_err = std::max(max_err, err);
      }
      last_err = ref.p - X_now;
    }
    cmd.stamp(ee.stamp());
    for (int k = 0; k < nu; ++k) cmd.torque()[static_cast<std::size_t>(k)] = tau(k);
    cmd_writer.write(cmd);
    ++cycle;
    if (cycle % 10 == 0) publishStatus();
  }

  void publishStatus() {
    status.stamp(ee.stamp());
    status.mode(mode);
    status.trajectory_id(plan ? running_id : 0);
    status.error_x(last_err.x());
    status.error_y(last_err.y());
    status.rms_error(err_count ? std::sqrt(sum_sq / static_cast<double>(err_count)) : 0.0);
    status.max_error(max_err);
    status.cycles(cycle);
    status.saturated_cycles(saturated);
    status.rejected_inputs(rejected);
    status_writer.write(status);
  }

  model::Mechanism m;
  ctl::ControllerConfig cfg;
  ctl::ControllerKind kind = ctl::ControllerKind::kComputedTorque;
  dds::Participant participant;
  dds::Reader<msg::EndEffectorState> ee_reader;
  dds::Reader<msg::Trajectory> traj_reader;
  dds::Reader<msg::SupervisorState> sup_reader;
  dds::Writer<msg::DriveCommand> cmd_writer;
  dds::Writer<msg::ControllerStatus> status_writer;
  std::map<std::vector<int>, std::unique_ptr<Actuation>> actuations;
  Actuation* active = nullptr;
  std::vector<int> active_joints;
  int nu = 0;
  EventLog log{"controller"};
  msg::EndEffectorState ee;
  msg::Trajectory request;
  msg::SupervisorState sup;
  msg::DriveCommand cmd;
  msg::ControllerStatus status;
  std::map<std::uint32_t, msg::Trajectory> requests;
  std::optional<TrajectoryPlan> plan;
  ctl::EndEffectorState state;
  kin::ActuatorVector tau, tau_motion, tau_active;
  Eigen::Vector2d X_now = Eigen::Vector2d::Zero(), hold_point = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_err = Eigen::Vector2d::Zero();
  msg::Mode mode = msg::MODE_INIT;
  bool have_supervisor = false, started = false, has_last = false;
  std::uint32_t accepted_id = 0, running_id = 0, finished_id = 0;
  long long plan_t0_ns = 0;
  double sum_sq = 0.0, max_err = 0.0;
  std::uint64_t err_count = 0, cycle = 0, saturated = 0, rejected = 0, last_cycle = 0;
};

ControllerNode::ControllerNode(const model::Mechanism& m, const std::string& config_path,
                               const std::string& controller, const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, config_path, controller, args)) {}

ControllerNode::~ControllerNode() = default;

int ControllerNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  while (!stop.load()) {
    s.pollSupervisor();
    s.pollTrajectories();
    if (!s.ee_reader.wait(std::chrono::milliseconds(100))) continue;
    while (s.ee_reader.take(s.ee)) {
      if (!s.eeUsable() || (s.has_last && s.ee.stamp().cycle() <= s.last_cycle)) {
        ++s.rejected;
        s.ee_reader.countRejected();
        continue;  // no command for an unusable estimate: the gateway's watchdog takes over
      }
      s.has_last = true;
      s.last_cycle = s.ee.stamp().cycle();
      s.pollSupervisor();
      s.cycleOnce();
    }
  }
  return 0;
}

}  // namespace pkm::svc
