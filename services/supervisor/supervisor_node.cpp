#include "supervisor_node.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>

#include "pkm/control/controller_config_loader.hpp"
#include "pkm/control/trajectory_check.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/yaml_field.hpp"
#include "pkm/singularity/measures.hpp"
#include "trajectory_plan.hpp"

namespace pkm::svc {

SupervisorConfig loadSupervisorConfig(const std::string& path) {
  const std::string text = model::readConfigFile(path);
  const model::Field root = model::Field::root(&path, model::parseYaml(text, path));
  SupervisorConfig c;
  const model::Field s = root.child("supervisor");
  if (!s.defined()) return c;
  s.rejectUnknownKeys({"sigma_warn", "sigma_hold", "residual_limit", "chain_margin",
                       "heartbeat_period", "singularity_period"});
  if (auto f = s.child("sigma_warn"); f.defined()) c.sigma_warn = f.positive();
  if (auto f = s.child("sigma_hold"); f.defined()) c.sigma_hold = f.positive();
  if (c.sigma_hold > c.sigma_warn) s.child("sigma_hold").fail("must not exceed sigma_warn");
  if (auto f = s.child("residual_limit"); f.defined()) c.residual_limit = f.positive();
  if (auto f = s.child("chain_margin"); f.defined()) c.chain_margin = f.positive();
  if (auto f = s.child("heartbeat_period"); f.defined()) c.heartbeat_period = f.positive();
  if (auto f = s.child("singularity_period"); f.defined()) c.singularity_period = f.positive();
  return c;
}

namespace {
const char* modeName(msg::Mode m) {
  switch (m) {
    case msg::MODE_INIT:
      return "INIT";
    case msg::MODE_READY:
      return "READY";
    case msg::MODE_RUNNING:
      return "RUNNING";
    case msg::MODE_DEGRADED:
      return "DEGRADED";
    case msg::MODE_HOLD:
      return "HOLD";
    case msg::MODE_ESTOP:
      return "ESTOP";
    case msg::MODE_FAULT:
      return "FAULT";
  }
  return "?";
}

// A peer watched through one of its writers: alive while its liveliness is asserted or its
// samples keep arriving (dds::writersAlive).
struct Peer {
  const char* name;
  const dds::ReaderBase* reader;
  bool seen = false;
  bool reported = false;  ///< its loss is in the reason already
  bool alive() const { return dds::writersAlive(reader->status(), kPeerSilenceNs); }
};
}  // namespace

struct SupervisorNode::Impl {
  Impl(const model::Mechanism& mech, const std::string& config_path, const ServiceArgs& args)
      : m(mech),
        cfg(loadSupervisorConfig(config_path)),
        limits(ctl::loadControllerConfig(config_path, mech).trajectory),
        full(kin::Geometry::fromMechanism(mech)),
        active(full),
        participant(participantOptions(args, "pkm-supervisor")),
        js_reader(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "reader", args.lockstep)),
        ee_reader(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "reader", args.lockstep)),
        cmd_reader(participant, dds::kDriveCommandTopic,
                   cyclicProfile("drive_command", "reader", args.lockstep)),
        status_reader(participant, dds::kDriveStatusTopic, "drive_status_reader"),
        traj_reader(participant, dds::kTrajectoryTopic, "trajectory_reader"),
        op_reader(participant, dds::kOperatorCommandTopic, "operator_command_reader"),
        state_writer(participant, dds::kSupervisorStateTopic, "supervisor_state_writer"),
        sing_writer(participant, dds::kSingularityTopic, "singularity_writer") {
    limits.min_singular_value = std::max(limits.min_singular_value, cfg.sigma_hold);
    peers = {Peer{"gateway", &js_reader}, Peer{"estimator", &ee_reader},
             Peer{"controller", &cmd_reader}};
    setActive(m.actuated);
  }

  void setActive(const std::vector<int>& joints) {
    active_joints = joints;
    active = full.withActuated(joints);
    state.active_joints().assign(joints.begin(), joints.end());
  }

  void setMode(msg::Mode mode, const std::string& why) {
    if (mode == state.mode() && why == state.reason()) return;
    spdlog::log(mode == msg::MODE_ESTOP || mode == msg::MODE_FAULT ? spdlog::level::warn
                                                                   : spdlog::level::info,
                "supervisor: {} -> {}: {}", modeName(state.mode()), modeName(mode), why);
    state.mode(mode);
    state.reason(why.substr(0, 255));
    if (mode == msg::MODE_HOLD || mode == msg::MODE_ESTOP || mode == msg::MODE_FAULT) {
      state.accepted_trajectory(0);
      running = false;
    }
    dirty = true;
  }

  bool stopped() const {
    return state.mode() == msg::MODE_ESTOP || state.mode() == msg::MODE_FAULT;
  }

  // The operating mode with all else well: DEGRADED with a drive lost, else READY/RUNNING.
  msg::Mode normalMode() const {
    if (!faulted.empty()) return msg::MODE_DEGRADED;
    return running ? msg::MODE_RUNNING : msg::MODE_READY;
  }

  void updateFaults(const std::set<int>& now_faulted, const std::string& why) {
    if (now_faulted == faulted) return;
    faulted = now_faulted;
    std::vector<int> remaining;
    for (int j : m.actuated) {
      if (!faulted.contains(j)) remaining.push_back(j);
    }
    if (remaining.size() < 2) {
      setMode(msg::MODE_ESTOP, why + ": fewer than 2 drives left");
      return;
    }
    setActive(remaining);
    // A trajectory accepted for the old actuation is not valid for the new one.
    state.accepted_trajectory(0);
    running = false;
    if (!stopped() && state.mode() != msg::MODE_INIT && state.mode() != msg::MODE_HOLD) {
      setMode(normalMode(), faulted.empty() ? "all drives available"
                                            : why + ": degraded mode on the remaining drives");
    }
    dirty = true;
  }

  void pollOperator() {
    while (op_reader.take(op)) {
      if (static_cast<std::uint32_t>(op.action()) >
          static_cast<std::uint32_t>(msg::OPERATOR_CLEAR_FAULTED)) {
        op_reader.countRejected();
        continue;
      }
      std::set<int> f = operator_faulted;
      switch (op.action()) {
        case msg::OPERATOR_ESTOP:
          setMode(msg::MODE_ESTOP, "operator emergency stop");
          break;
        case msg::OPERATOR_HOLD:
          if (!stopped()) setMode(msg::MODE_HOLD, "operator hold");
          break;
        case msg::OPERATOR_ENABLE:
          // Enabling the drives is the gateway's business; it changes no supervisor mode
          // (leaving ESTOP, FAULT or HOLD takes a reset).
          dirty = true;
          break;
        case msg::OPERATOR_RESET:
          if (const char* missing = missingPeer()) {
            // Not a fault: the peer may still be starting. The mode stays until it is up.
            if (state.mode() != msg::MODE_INIT) {
              setMode(state.mode(), std::string("reset refused: ") + missing + " not running");
            }
          } else if (ready_inputs) {
            running = false;
            for (Peer& p : peers) p.seen = true;
            setMode(normalMode(), "operator reset");
          }
          break;
        case msg::OPERATOR_MARK_FAULTED:
          f.insert(op.joint());
          break;
        case msg::OPERATOR_CLEAR_FAULTED:
          f.erase(op.joint());
          break;
        default:
          break;
      }
      if (op.action() == msg::OPERATOR_MARK_FAULTED || op.action() == msg::OPERATOR_CLEAR_FAULTED) {
        if (std::find(m.actuated.begin(), m.actuated.end(), op.joint()) == m.actuated.end()) {
          op_reader.countRejected();
          continue;
        }
        operator_faulted = f;
        refreshFaults("operator marked " + model::jointName(op.joint(), m.numChains()) +
                      (op.action() == msg::OPERATOR_MARK_FAULTED ? " faulted" : " healthy"));
      }
    }
  }

  void refreshFaults(const std::string& why) {
    std::set<int> f = operator_faulted;
    f.insert(drive_faulted.begin(), drive_faulted.end());
    updateFaults(f, why);
  }

  const char* missingPeer() const {
    for (const Peer& p : peers) {
      if (!p.alive()) return p.name;
    }
    return nullptr;
  }

  // A lost peer stops the stack. Every lost peer is named: a killed estimator also silences
  // the controller (no ee_state, no command), and whichever the watch notices first, the
  // reason ends up with both. After a reset, a peer still gone stops the stack again.
  void watchPeers() {
    const bool was_stopped = stopped();
    std::string lost;
    for (Peer& p : peers) {
      if (p.alive()) {
        p.seen = true;
        p.reported = false;
        continue;
      }
      if (!p.seen || (was_stopped && p.reported)) continue;
      p.reported = true;
      lost += (lost.empty() ? "" : "; ") + std::string(p.name) + " lost (liveliness)";
    }
    if (lost.empty()) return;
    if (!was_stopped) {
      setMode(msg::MODE_ESTOP, lost);
    } else {
      setMode(state.mode(), state.reason().to_string() + "; " + lost);
    }
  }

  void pollJointState() {
    bool any = false;
    while (js_reader.take(js)) any = true;
    if (!any) return;
    std::set<int> f;
    const std::size_t n = std::min(js.joint().size(), js.drive_state().size());
    for (std::size_t k = 0; k < n; ++k) {
      if (js.drive_state()[k] == msg::DRIVE_FAULT) f.insert(js.joint()[k]);
    }
    if (f != drive_faulted) {
      drive_faulted = f;
      refreshFaults(f.empty() ? "drive fault cleared" : "drive fault reported");
    }
  }

  void pollDriveStatus() {
    while (status_reader.take(drive_status)) {
    }
  }

  // Singularity margin, workspace and residual at the newest estimate.
  void pollEstimate() {
    bool any = false;
    while (ee_reader.take(ee)) any = true;
    if (!any) return;
    const int n = full.numJoints();
    if (!ee.valid() || static_cast<int>(ee.theta().size()) != n || !std::isfinite(ee.x()) ||
        !std::isfinite(ee.y())) {
      ee_reader.countRejected();
      return;
    }
    X_now = Eigen::Vector2d(ee.x(), ee.y());
    now_ns = ee.stamp().time_ns();
    kin::JointVector q(n);
    for (int j = 0; j < n; ++j) q(j) = ee.theta()[static_cast<std::size_t>(j)];
    double chain_margin = 1.0;
    for (int c = 0; c < full.num_chains; ++c) {
      chain_margin = std::min(chain_margin, std::fabs(std::sin(q(full.phi(c)) - q(full.theta(c)))));
    }
    kin::VelocityMap J;
    sigma = 0.0;
    cond = std::numeric_limits<double>::infinity();
    if (kin::velocityMap(active, q, J) == kin::Status::kOk) {
      kin::ActuationJacobianT GT;
      kin::actuationJacobianT(active, J, GT);
      const sing::SingularValues2 sv = sing::singularValues(GT);
      sigma = sv.min;
      cond = sv.condition();
    }
    ready_inputs = true;
    if (state.mode() == msg::MODE_INIT) {
      // READY once every peer's writers are alive (liveliness), not just on the first sample.
      if (const char* missing = missingPeer()) {
        setMode(msg::MODE_INIT, std::string("waiting for the ") + missing);
      } else {
        setMode(normalMode(), "gateway, estimator and controller up");
      }
    }
    if (stopped()) return;
    if (ee.residual() > cfg.residual_limit) {
      std::ostringstream why;
      why << "encoder-consistency residual " << ee.residual() << " rad above "
          << cfg.residual_limit;
      setMode(msg::MODE_ESTOP, why.str());
    } else if (chain_margin < cfg.chain_margin && state.mode() != msg::MODE_HOLD) {
      std::ostringstream why;
      why << "workspace limit: a chain is nearly stretched or folded (|sin| = " << chain_margin
          << ")";
      setMode(msg::MODE_HOLD, why.str());
    } else if (sigma < cfg.sigma_hold && state.mode() != msg::MODE_HOLD) {
      std::ostringstream why;
      why << "sigma_min(G^T) = " << sigma << " rad/m below the hold threshold " << cfg.sigma_hold;
      setMode(msg::MODE_HOLD, why.str());
    }
    if (running && now_ns > plan_end_ns) {
      running = false;
      if (state.mode() == msg::MODE_RUNNING) setMode(normalMode(), "trajectory finished");
    }
  }

  void pollTrajectories() {
    while (traj_reader.take(request)) {
      if (request.id() == 0 || seen_ids.contains(request.id())) continue;
      seen_ids.insert(request.id());
      std::string why;
      if (stopped() || state.mode() == msg::MODE_HOLD || state.mode() == msg::MODE_INIT) {
        why = std::string("mode is ") + modeName(state.mode());
      } else {
        try {
          const TrajectoryPlan plan = makePlan(request, X_now);
          for (const auto* part : {&plan.approach, &plan.motion}) {
            if (!*part || !why.empty()) continue;
            const ctl::TrajectoryCheck check = ctl::checkTrajectory(active, **part, limits);
            if (!check.ok) why = check.reason;
          }
          if (why.empty()) {
            state.accepted_trajectory(request.id());
            running = true;
            plan_end_ns = now_ns + static_cast<long long>(std::min(plan.duration(), 1e9) * 1e9);
            std::ostringstream ok;
            ok << "trajectory " << request.id() << " accepted for "
               << (faulted.empty() ? "all drives" : "the remaining drives");
            setMode(normalMode(), ok.str());
          }
        } catch (const std::exception& e) {
          why = e.what();
        }
      }
      if (!why.empty()) {
        state.rejected_trajectory(request.id());
        std::ostringstream r;
        r << "trajectory " << request.id() << " rejected: " << why;
        state.reason(r.str().substr(0, 255));
        spdlog::warn("supervisor: {}", r.str());
      }
      dirty = true;
    }
  }

  void publish(long long wall_ns) {
    if (dirty ||
        wall_ns - last_heartbeat_ns >= static_cast<long long>(cfg.heartbeat_period * 1e9)) {
      state.time_ns(wall_ns);
      state.sequence_number(state.sequence_number() + 1);
      state_writer.write(state);
      last_heartbeat_ns = wall_ns;
      dirty = false;
    }
    if (wall_ns - last_sing_ns >= static_cast<long long>(cfg.singularity_period * 1e9)) {
      msg::SingularityStatus s;
      s.stamp(ee.stamp());
      s.sigma_min(sigma);
      s.condition(cond);
      s.sigma_warn(cfg.sigma_warn);
      s.sigma_hold(cfg.sigma_hold);
      s.warning(sigma < cfg.sigma_warn);
      s.hold(sigma < cfg.sigma_hold);
      sing_writer.write(s);
      last_sing_ns = wall_ns;
    }
  }

  model::Mechanism m;
  SupervisorConfig cfg;
  ctl::TrajectoryLimits limits;
  kin::Geometry full, active;
  dds::Participant participant;
  dds::Reader<msg::JointState> js_reader;
  dds::Reader<msg::EndEffectorState> ee_reader;
  dds::Reader<msg::DriveCommand> cmd_reader;
  dds::Reader<msg::DriveStatus> status_reader;
  dds::Reader<msg::Trajectory> traj_reader;
  dds::Reader<msg::OperatorCommand> op_reader;
  dds::Writer<msg::SupervisorState> state_writer;
  dds::Writer<msg::SingularityStatus> sing_writer;
  std::vector<Peer> peers;
  std::vector<int> active_joints;
  std::set<int> faulted, operator_faulted, drive_faulted;
  std::set<std::uint32_t> seen_ids;
  msg::SupervisorState state;
  msg::JointState js;
  msg::EndEffectorState ee;
  msg::DriveStatus drive_status;
  msg::Trajectory request;
  msg::OperatorCommand op;
  Eigen::Vector2d X_now = Eigen::Vector2d::Zero();
  double sigma = 0.0, cond = 0.0;
  long long now_ns = 0, plan_end_ns = 0, last_heartbeat_ns = 0, last_sing_ns = 0;
  bool ready_inputs = false, running = false, dirty = true;
};

SupervisorNode::SupervisorNode(const model::Mechanism& m, const std::string& config_path,
                               const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, config_path, args)) {}

SupervisorNode::~SupervisorNode() = default;

int SupervisorNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  s.state.mode(msg::MODE_INIT);
  s.state.reason("waiting for the gateway and the estimator");
  while (!stop.load()) {
    s.ee_reader.wait(std::chrono::milliseconds(10));
    s.pollOperator();
    s.pollJointState();
    s.pollDriveStatus();
    s.pollEstimate();
    s.pollTrajectories();
    s.watchPeers();
    {  // drain drive_command samples (read only for the controller's liveliness)
      msg::DriveCommand c;
      while (s.cmd_reader.take(c)) {
      }
    }
    s.publish(monotonicNs());
  }
  return 0;
}

}  // namespace pkm::svc
