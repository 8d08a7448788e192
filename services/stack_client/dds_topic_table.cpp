#include "dds_topic_table.hpp"

#include "pkm/cmdline/cmdline.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::stack_client {

std::string TopicInfo::profile(const std::string& role, bool lockstep) const {
  return std::string(short_name) + (cyclic && lockstep ? "_lockstep_" : "_") + role;
}

std::string TopicInfo::monitorProfile() const {
  return stateful ? profile("reader", false) : std::string("monitor_reader");
}

const std::vector<TopicInfo>& topicTable() {
  static const std::vector<TopicInfo> table = {
      {dds::kJointStateTopic, "joint_state", "pkm::msg::JointState", "gateway",
       "estimator, supervisor", "control rate", true, false},
      {dds::kEeStateTopic, "ee_state", "pkm::msg::EndEffectorState", "estimator",
       "controller, supervisor", "control rate", true, false},
      {dds::kDriveCommandTopic, "drive_command", "pkm::msg::DriveCommand", "controller", "gateway",
       "control rate", true, false},
      {dds::kDriveStatusTopic, "drive_status", "pkm::msg::DriveStatus", "gateway", "supervisor",
       "on change + 10 Hz", false, true},
      {dds::kTrajectoryTopic, "trajectory", "pkm::msg::Trajectory", "commander (pkm move/circle)",
       "supervisor, controller", "on request", false, true},
      {dds::kSupervisorStateTopic, "supervisor_state", "pkm::msg::SupervisorState", "supervisor",
       "all", "on change + heartbeat", false, true},
      {dds::kSingularityTopic, "singularity", "pkm::msg::SingularityStatus", "supervisor",
       "monitors", "100 Hz", false, false},
      {dds::kOperatorCommandTopic, "operator_command", "pkm::msg::OperatorCommand",
       "CLI (pkm enable/estop/...)", "supervisor, gateway", "on request", false, false},
      {dds::kControllerStatusTopic, "controller_status", "pkm::msg::ControllerStatus", "controller",
       "monitors", "100 Hz", false, false},
  };
  return table;
}

const TopicInfo& findTopic(const std::string& name) {
  for (const auto& t : topicTable()) {
    if (name == t.name || name == t.short_name) return t;
  }
  std::string known;
  for (const auto& t : topicTable()) known += std::string(known.empty() ? "" : ", ") + t.short_name;
  throw cmdline::UsageError("unknown topic '" + name + "' (topics: " + known + ")");
}

}  // namespace pkm::stack_client
