#include "supervisor_node.hpp"

#include <algorithm>
#include <array>

#include <spdlog/spdlog.h>

#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/convert.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/model/yaml_field.hpp"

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

struct SupervisorNode::Impl {
  Impl(const model::Mechanism& m, const std::string& config_path, const ServiceArgs& args)
      : core(m, loadSupervisorConfig(config_path),
             ctl::loadControllerConfig(config_path, m).trajectory),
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
    faulted_joints.reserve(kin::kMaxJoints);
    faulted_codes.reserve(kin::kMaxJoints);
  }

  // A peer watched through one of its writers: alive while its liveliness is asserted or
  // its samples keep arriving (dds::writersAlive).
  PeerLiveness liveness() const {
    return {dds::writersAlive(js_reader.status(), kPeerSilenceNs),
            dds::writersAlive(ee_reader.status(), kPeerSilenceNs),
            dds::writersAlive(cmd_reader.status(), kPeerSilenceNs)};
  }

  // The core's notes, logged here (outside the core).
  void logNotes() {
    for (const SupervisorNote& n : core.notes()) {
      if (n.kind == SupervisorNote::Kind::kTrajectoryRejected) {
        spdlog::warn("supervisor: {}", n.text);
      } else {
        spdlog::log(n.to == Mode::kEstop || n.to == Mode::kFault ? spdlog::level::warn
                                                                 : spdlog::level::info,
                    "supervisor: {} -> {}: {}", modeName(n.from), modeName(n.to), n.text);
      }
    }
    core.notes().clear();
  }

  void pollOperator() {
    while (op_reader.take(op)) {
      const OperatorCommandSample o = dds::operatorCommand(op);
      if (core.onOperator(o.action, o.joint, liveness()) == SupervisorStatus::kRejected) {
        op_reader.countRejected();
      }
    }
  }

  void pollJointState() {
    bool any = false;
    while (js_reader.take(js)) any = true;
    if (!any) return;
    dds::faultedJoints(js, faulted_joints);
    faulted_codes.clear();
    for (const int j : faulted_joints) {
      faulted_codes.push_back(
          j >= 0 && j < kin::kMaxJoints ? status_codes[static_cast<std::size_t>(j)] : 0U);
    }
    if (core.onDriveFaults(faulted_joints, faulted_codes) == SupervisorStatus::kRejected) {
      js_reader.countRejected();
    }
  }

  // The fault codes per joint of the newest drive_status, for the drive fault table.
  void pollDriveStatus() {
    while (status_reader.take(drive_status)) dds::faultCodesByJoint(drive_status, status_codes);
  }

  void pollEstimate() {
    bool any = false;
    while (ee_reader.take(ee)) any = true;
    if (!any) return;
    if (core.onEstimate(dds::estimateSample(ee), liveness()) == SupervisorStatus::kRejected) {
      ee_reader.countRejected();
    }
  }

  void pollTrajectories() {
    while (traj_reader.take(request)) core.onTrajectory(dds::trajectoryRequest(request));
  }

  void publish(long long wall_ns) {
    const SupervisorConfig& cfg = core.config();
    if (core.takeChanged() ||
        wall_ns - last_heartbeat_ns >= static_cast<long long>(cfg.heartbeat_period * 1e9)) {
      SupervisorStateOut out;
      out.time_ns = wall_ns;
      out.sequence_number = ++sequence_number;
      out.mode = core.mode();
      out.active_joints = std::span<const int>(core.activeJoints());
      out.accepted_trajectory = core.acceptedTrajectory();
      out.rejected_trajectory = core.rejectedTrajectory();
      out.reason = core.reason().c_str();
      dds::toMsg(out, state);
      state_writer.write(state);
      last_heartbeat_ns = wall_ns;
    }
    if (wall_ns - last_sing_ns >= static_cast<long long>(cfg.singularity_period * 1e9)) {
      SingularityOut out;
      out.stamp = dds::toStamp(ee.stamp());
      out.sigma_min = core.sigmaMin();
      out.condition = core.condition();
      out.sigma_warn = cfg.sigma_warn;
      out.sigma_hold = cfg.sigma_hold;
      out.warning = core.sigmaMin() < cfg.sigma_warn;
      out.hold = core.sigmaMin() < cfg.sigma_hold;
      dds::toMsg(out, singularity);
      sing_writer.write(singularity);
      last_sing_ns = wall_ns;
    }
  }

  SupervisorCore core;
  dds::Participant participant;
  dds::Reader<msg::JointState> js_reader;
  dds::Reader<msg::EndEffectorState> ee_reader;
  dds::Reader<msg::DriveCommand> cmd_reader;
  dds::Reader<msg::DriveStatus> status_reader;
  dds::Reader<msg::Trajectory> traj_reader;
  dds::Reader<msg::OperatorCommand> op_reader;
  dds::Writer<msg::SupervisorState> state_writer;
  dds::Writer<msg::SingularityStatus> sing_writer;
  std::vector<int> faulted_joints;
  std::vector<std::uint32_t> faulted_codes;
  std::array<std::uint32_t, kin::kMaxJoints> status_codes{};
  msg::SupervisorState state;
  msg::SingularityStatus singularity;
  std::uint64_t sequence_number = 0;
  msg::JointState js;
  msg::EndEffectorState ee;
  msg::DriveStatus drive_status;
  msg::Trajectory request;
  msg::OperatorCommand op;
  long long last_heartbeat_ns = 0, last_sing_ns = 0;
};

SupervisorNode::SupervisorNode(const model::Mechanism& m, const std::string& config_path,
                               const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, config_path, args)) {}

SupervisorNode::~SupervisorNode() = default;

int SupervisorNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  while (!stop.load()) {
    s.ee_reader.wait(std::chrono::milliseconds(10));
    s.pollOperator();
    s.pollDriveStatus();  // first: the codes of the faults joint_state shows
    s.pollJointState();
    s.pollEstimate();
    s.pollTrajectories();
    // A peer that leaves once the stop is on is no loss: pkm launch stops the services together.
    if (!stop.load()) s.core.watchPeers(s.liveness());
    s.logNotes();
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
