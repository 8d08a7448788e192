#include "dds_stack_readiness.hpp"

#include <thread>

#include "dds_topic_table.hpp"

namespace pkm::stack_client {

std::string unansweredServers(const dds::Participant& participant) {
  std::string out;
  for (const auto& s : participant.unansweredDiscoveryServers()) {
    out += "; no answer from discovery " + s +
           " (is `fastdds discovery` running there, and the "
           "address reachable?)";
  }
  return out;
}

const std::vector<std::string>& stackServices() {
  static const std::vector<std::string> s = {"gateway", "estimator", "controller", "supervisor"};
  return s;
}

namespace {
struct WriterCheck {  // a service's writer, seen by our reader
  std::string service;
  std::unique_ptr<dds::ReaderBase> reader;
  std::string topic;
};
}  // namespace

struct StackReadiness::Impl {
  std::vector<WriterCheck> writers;
  std::unique_ptr<dds::Reader<msg::SupervisorState>> state_reader;
  std::unique_ptr<dds::Writer<msg::OperatorCommand>> op_writer;
  std::unique_ptr<dds::Writer<msg::Trajectory>> traj_writer;
  int op_readers = 0;    // expected readers of operator_command
  int traj_readers = 0;  // expected readers of trajectory
  bool need_state = false;
};

StackReadiness::StackReadiness(dds::Participant& p, const std::set<std::string>& services)
    : impl_(std::make_unique<Impl>()) {
  const std::vector<std::pair<std::string, std::string>> writes = {
      {"gateway", "joint_state"},          {"gateway", "drive_status"},
      {"estimator", "ee_state"},           {"controller", "drive_command"},
      {"controller", "controller_status"}, {"supervisor", "supervisor_state"},
      {"supervisor", "singularity"}};
  for (const auto& [service, name] : writes) {
    if (!services.contains(service)) continue;
    const TopicInfo& t = findTopic(name);
    if (name == "supervisor_state") {
      impl_->state_reader =
          std::make_unique<dds::Reader<msg::SupervisorState>>(p, t.name, t.monitorProfile());
      impl_->need_state = true;
      continue;
    }
    // Only the matched count is read: the sample type does not matter for the check, but the
    // reader must be of the topic's registered type.
    std::unique_ptr<dds::ReaderBase> r = std::make_unique<dds::ReaderBase>(
        p, t.name, t.type, t.monitorProfile(), dds::EndpointCallbacks{});
    impl_->writers.push_back({service, std::move(r), name});
  }
  // The services' command readers are seen through writers of ours; an identity that may not
  // publish a command topic (DDS Security's read-only monitor) checks the services' writers only.
  impl_->op_readers = !p.mayPublish(dds::kOperatorCommandTopic)
                          ? 0
                          : static_cast<int>(services.contains("gateway")) +
                                static_cast<int>(services.contains("supervisor"));
  impl_->traj_readers = !p.mayPublish(dds::kTrajectoryTopic)
                            ? 0
                            : static_cast<int>(services.contains("controller")) +
                                  static_cast<int>(services.contains("supervisor"));
  if (impl_->op_readers > 0) {
    impl_->op_writer = std::make_unique<dds::Writer<msg::OperatorCommand>>(
        p, dds::kOperatorCommandTopic, "operator_command_writer");
  }
  if (impl_->traj_readers > 0) {
    impl_->traj_writer = std::make_unique<dds::Writer<msg::Trajectory>>(p, dds::kTrajectoryTopic,
                                                                        "trajectory_writer");
  }
}

StackReadiness::~StackReadiness() = default;

std::vector<std::string> StackReadiness::missing() {
  std::vector<std::string> out;
  for (const auto& w : impl_->writers) {
    if (w.reader->status().matched.load() < 1) {
      out.push_back(w.topic + " writer (" + w.service + ")");
    }
  }
  if (impl_->state_reader) {
    msg::SupervisorState s;
    while (impl_->state_reader->take(s)) state_ = s;
    if (impl_->state_reader->status().matched.load() < 1) {
      out.push_back("supervisor_state writer (supervisor)");
    } else if (!state_) {
      out.push_back("a supervisor_state sample (supervisor)");
    }
  }
  if (impl_->op_writer && impl_->op_writer->status().matched.load() < impl_->op_readers) {
    out.push_back("operator_command readers (" +
                  std::to_string(impl_->op_writer->status().matched.load()) + " of " +
                  std::to_string(impl_->op_readers) + ": gateway, supervisor)");
  }
  if (impl_->traj_writer && impl_->traj_writer->status().matched.load() < impl_->traj_readers) {
    out.push_back("trajectory readers (" +
                  std::to_string(impl_->traj_writer->status().matched.load()) + " of " +
                  std::to_string(impl_->traj_readers) + ": controller, supervisor)");
  }
  return out;
}

bool StackReadiness::waitReady(std::chrono::milliseconds timeout, const std::atomic<bool>* stop) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (missing().empty()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    if (stop != nullptr && stop->load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // discovery is asynchronous
  }
}

}  // namespace pkm::stack_client
