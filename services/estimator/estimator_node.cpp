#include "estimator_node.hpp"

#include "estimator_core.hpp"
#include "event_log.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/dds/convert.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/wakeup.hpp"

namespace pkm::svc {

namespace {
// The longest the thread sleeps without a sample: how soon it sees a stop request.
constexpr std::chrono::milliseconds kIdleSlice{100};
}  // namespace

struct EstimatorNode::Impl {
  Impl(const model::Mechanism& m, const std::string& config_path, const ServiceArgs& args)
      : core(kin::Geometry::fromMechanism(m), ctl::loadControllerConfig(config_path, m).estimator),
        participant(participantOptions(args, "pkm-estimator")),
        js_reader(participant, dds::kJointStateTopic,
                  cyclicProfile("joint_state", "reader", args.lockstep), wakeOnData()),
        ee_writer(participant, dds::kEeStateTopic,
                  cyclicProfile("ee_state", "writer", args.lockstep)) {
    dds::sizeFor(core.geometry().numJoints(), ee);
    js.joint().reserve(kin::kMaxJoints);
    js.position().reserve(kin::kMaxJoints);
    js.velocity().reserve(kin::kMaxJoints);
    js.torque().reserve(kin::kMaxJoints);
    js.drive_state().reserve(kin::kMaxJoints);
  }

  dds::EndpointCallbacks wakeOnData() {
    dds::EndpointCallbacks c;
    c.wakeup = &wake;
    return c;
  }

  // One cycle per joint_state taken; returns when none is pending.
  void drain() {
    while (js_reader.take(js)) {
      switch (core.update(dds::jointSample(js))) {
        case EstimatorStatus::kRejected:
          js_reader.countRejected();
          log.push(Level::kWarn, "joint_state rejected", js.stamp().cycle());
          continue;
        case EstimatorStatus::kColdStartFailed:
          log.push(Level::kError, "no FK solution on the configured branch", core.lastCycle());
          break;
        case EstimatorStatus::kUpdateFailed:
          log.push(Level::kWarn, "FK update failed; estimate kept", core.lastCycle());
          break;
        case EstimatorStatus::kOk:
          break;
      }
      publish();
    }
  }

  void publish() {
    dds::toMsg(dds::toStamp(js.stamp()), core.estimate(), core.rejectedInputs(), ee);
    ee_writer.write(ee);
  }

  EstimatorCore core;
  dds::Wakeup wake;  // before the reader that posts to it, so it outlives it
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
    const std::uint32_t seen = s.wake.epoch();  // before the drain: a later sample moves it
    s.drain();
    s.wake.waitFor(seen, kIdleSlice);  // wakes on the next joint_state (or to check `stop`)
  }
  return 0;
}

}  // namespace pkm::svc
