#pragma once
// The nine pkm topics (DESIGN.md, "Processes and topics") as the command line sees them:
// names, IDL types, who writes and reads them, their QoS profiles in deploy/dds/.

#include <string>
#include <vector>

namespace pkm::stack_client {

struct TopicInfo {
  const char* name;        ///< "pkm/joint_state"
  const char* short_name;  ///< "joint_state" (also the profile prefix)
  const char* type;        ///< registered type name, "pkm::msg::JointState"
  const char* from;        ///< writing process(es)
  const char* to;          ///< reading processes
  const char* rate;        ///< nominal rate
  bool cyclic;             ///< one sample per control cycle (has *_lockstep_* profiles)
  bool stateful;           ///< reliable + transient-local: a late reader gets the last value

  /// "<topic>_writer" / "<topic>_reader", or "<topic>_lockstep_<role>" for a cyclic topic
  /// in lock-step.
  std::string profile(const std::string& role, bool lockstep) const;
  /// The profile a passive monitor (pkm echo / status / launch) reads with: the topic's own
  /// reader for state topics (to get the last value at once), "monitor_reader" (best-effort,
  /// no deadline, so compatible with both real-time and lock-step writers) for the rest.
  std::string monitorProfile() const;
};

const std::vector<TopicInfo>& topicTable();

/// "joint_state" or "pkm/joint_state" -> its entry; throws cmdline::UsageError listing the topics.
const TopicInfo& findTopic(const std::string& name);

}  // namespace pkm::stack_client
