#pragma once
// The topics of DESIGN.md and their IDL types.

#include <pkm_msgs.h>

namespace pkm::dds {

inline constexpr const char* kJointStateTopic = "pkm/joint_state";
inline constexpr const char* kEeStateTopic = "pkm/ee_state";
inline constexpr const char* kDriveCommandTopic = "pkm/drive_command";
inline constexpr const char* kDriveStatusTopic = "pkm/drive_status";
inline constexpr const char* kTrajectoryTopic = "pkm/trajectory";
inline constexpr const char* kSupervisorStateTopic = "pkm/supervisor_state";
inline constexpr const char* kSingularityTopic = "pkm/singularity";
inline constexpr const char* kOperatorCommandTopic = "pkm/operator_command";
inline constexpr const char* kControllerStatusTopic = "pkm/controller_status";

/// Registers the pkm TypeObjects and builds their DynamicTypes, once per process (idempotent).
/// Participant does it before it creates its DomainParticipant; code that creates a raw Fast
/// DDS participant must call it first (see topics.cpp, Fast-DDS issue #2926).
void registerTypes();

/// The registered type name of each IDL type (specialised in topics.cpp).
template <class T>
struct MessageType {
  static const char* name();
};

}  // namespace pkm::dds
