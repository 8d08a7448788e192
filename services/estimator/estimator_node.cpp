#include "estimator_node.hpp"

#include "estimator_core.hpp"
#include "event_log.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/endpoint.hpp"

namespace pkm::svc {

struct EstimatorNode::Impl {
  Impl(const model::Mechanism& m, const std::string& config_path, const ServiceArgs& args)
      : core(kin::Geometry::fromMechanism(m), ctl::loadControllerConfig(config_path, m).estimator),
        participant(participantOptions(args, "pkm-estimator")),
        js_reader(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "reader", args.lockstep)),
        ee_writer(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "writer", args.lockstep)) {
    const auto n = static_cast<std::size_t>(core.geometry().numJoints());
    ee.theta().resize(n);
    ee.theta_dot().resize(n);
    js.joint().reserve(kin::kMaxJoints);
    js.position().reserve(kin::kMaxJoints);
    js.velocity().reserve(kin::kMaxJoints);
    js.torque().reserve(kin::kMaxJoints);
    js.drive_state().reserve(kin::kMaxJoints);
  }

  void publish() {
    const Estimate& e = core.estimate();
    const ctl::EndEffectorState& s = *e.state;
    ee.stamp(js.stamp());
    ee.valid(e.valid);
    ee.x(s.X.x());
    ee.y(s.X.y());
    ee.vx(s.X_dot.x());
    ee.vy(s.X_dot.y());
    for (int j = 0; j < core.geometry().numJoints(); ++j) {
      ee.theta()[static_cast<std::size_t>(j)] = e.valid ? s.q(j) : 0.0;
      ee.theta_dot()[static_cast<std::size_t>(j)] = e.valid ? s.qd(j) : 0.0;
    }
    ee.residual(s.fk_residual);
    ee.sigma_min(e.sigma_min);
    ee.condition(e.condition);
    ee.rejected_inputs(core.rejectedInputs());
    ee_writer.write(ee);
  }

  EstimatorCore core;
  dds::Participant participant;
  dds::Reader<msg::JointState> js_reader;
  dds::Writer<msg::EndEffectorState> ee_writer;
  EventLog log{"estimator"};
  msg::JointState js;
  msg::EndEffectorState ee;
};

EstimatorNode::EstimatorNode(const model::Mechanism& m, const std::string& config_path,
                             const ServiceArgs& args)
    : impl_(std::make_unique<Impl>(m, config_path, args)) {}

EstimatorNode::~EstimatorNode() = default;

int EstimatorNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  while (!stop.load()) {
    if (!s.js_reader.wait(std::chrono::milliseconds(100))) continue;
    while (s.js_reader.take(s.js)) {
      const JointSample sample{
          s.js.stamp().cycle(), std::span<const int>(s.js.joint().data(), s.js.joint().size()),
          std::span<const double>(s.js.position().data(), s.js.position().size())};
      switch (s.core.update(sample)) {
        case EstimatorStatus::kRejected:
          s.js_reader.countRejected();
          s.log.push(Level::kWarn, "joint_state rejected", s.js.stamp().cycle());
          continue;
        case EstimatorStatus::kColdStartFailed:
          s.log.push(Level::kError, "no FK solution on the configured branch", s.core.lastCycle());
          break;
        case EstimatorStatus::kUpdateFailed:
          s.log.push(Level::kWarn, "FK update failed; estimate kept", s.core.lastCycle());
          break;
        case EstimatorStatus::kOk:
          break;
      }
      s.publish();
    }
  }
  return 0;
}

}  // namespace pkm::svc
