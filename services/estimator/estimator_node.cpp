#include "estimator_node.hpp"

#include <cmath>

#include "event_log.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/kinematics/forward_kinematics.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::svc {

struct EstimatorNode::Impl {
  Impl(const model::Mechanism& m, const std::string& config_path, const ServiceArgs& args)
      : geometry(kin::Geometry::fromMechanism(m)),
        participant(participantOptions(args, "pkm-estimator")),
        js_reader(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "reader", args.lockstep)),
        ee_writer(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "writer", args.lockstep)),
        estimator(geometry, ctl::loadControllerConfig(config_path, m).estimator) {
    const auto n = static_cast<std::size_t>(geometry.numJoints());
    ee.theta().resize(n);
    ee.theta_dot().resize(n);
    js.joint().reserve(kin::kMaxJoints);
    js.position().reserve(kin::kMaxJoints);
    js.velocity().reserve(kin::kMaxJoints);
    js.torque().reserve(kin::kMaxJoints);
    js.drive_state().reserve(kin::kMaxJoints);
    qa.resize(geometry.num_actuated);
  }

  // A joint_state is used only if it is for this mechanism's drives, finite, and newer.
  bool accept() {
    const int nu = geometry.num_actuated;
    if (static_cast<int>(js.position().size()) != nu || static_cast<int>(js.joint().size()) != nu) {
      return false;
    }
    for (int k = 0; k < nu; ++k) {
      if (js.joint()[static_cast<std::size_t>(k)] !=
          geometry.actuated[static_cast<std::size_t>(k)]) {
        return false;
      }
      const double p = js.position()[static_cast<std::size_t>(k)];
      if (!std::isfinite(p)) return false;
      qa(k) = p;
    }
    if (has_last && js.stamp().cycle() <= last_cycle) return false;  // repeated or old
    return true;
  }

  bool coldStart() {
    const kin::FkAllResult all = kin::solveForward(geometry, qa);  // configure-time path
    for (const auto& s : all.solutions) {
      if (s.branch == geometry.branch) {
        return estimator.reset(qa, s.X) == ctl::Status::kOk;
      }
    }
    return false;
  }

  void publish(bool valid) {
    const ctl::EndEffectorState& s = estimator.state();
    ee.stamp(js.stamp());
    ee.valid(valid);
    ee.x(s.X.x());
    ee.y(s.X.y());
    ee.vx(s.X_dot.x());
    ee.vy(s.X_dot.y());
    for (int j = 0; j < geometry.numJoints(); ++j) {
      ee.theta()[static_cast<std::size_t>(j)] = valid ? s.q(j) : 0.0;
      ee.theta_dot()[static_cast<std::size_t>(j)] = valid ? s.qd(j) : 0.0;
    }
    ee.residual(s.fk_residual);
    if (valid) {
      const sing::SingularValues2 sv = sing::singularValues(s.GT);
      ee.sigma_min(sv.min);
      ee.condition(sv.condition());
    } else {
      ee.sigma_min(0.0);
      ee.condition(0.0);
    }
    ee.rejected_inputs(rejected);
    ee_writer.write(ee);
  }

  kin::Geometry geometry;
  dds::Participant participant;
  dds::Reader<msg::JointState> js_reader;
  dds::Writer<msg::EndEffectorState> ee_writer;
  ctl::StateEstimator estimator;
  EventLog log{"estimator"};
  msg::JointState js;
  msg::EndEffectorState ee;
  kin::ActuatorVector qa;
  bool started = false, has_last = false;
  std::uint64_t last_cycle = 0, rejected = 0;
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
      if (!s.accept()) {
        ++s.rejected;
        s.js_reader.countRejected();
        s.log.push(Level::kWarn, "joint_state rejected", s.js.stamp().cycle());
        continue;
      }
      s.has_last = true;
      s.last_cycle = s.js.stamp().cycle();
      bool valid = false;
      if (!s.started) {
        s.started = s.coldStart();  // the first sample only: allocates, once
        valid = s.started;
        if (!s.started)
          s.log.push(Level::kError, "no FK solution on the configured branch", s.last_cycle);
      } else {
        valid = s.estimator.update(s.qa) == ctl::Status::kOk;
        if (!valid) s.log.push(Level::kWarn, "FK update failed; estimate kept", s.last_cycle);
      }
      s.publish(valid);
    }
  }
  return 0;
}

}  // namespace pkm::svc
