#pragma once
// The pkm topic types as JSON, field by field through the generated classes' accessors
// (enums by name), and a dispatch from a topic to its IDL type for generic tools.

#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "dds_topic_table.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::stack_client {

/// Keys in IDL order, so that samples print field by field as declared.
using Json = nlohmann::ordered_json;

const char* modeName(msg::Mode m);  ///< "RUNNING" for MODE_RUNNING ("?" when out of range)
const char* driveStateName(msg::DriveState s);
const char* trajectoryKindName(msg::TrajectoryKind k);
const char* operatorActionName(msg::OperatorAction a);

Json toJson(const msg::JointState& s);
Json toJson(const msg::EndEffectorState& s);
Json toJson(const msg::DriveCommand& s);
Json toJson(const msg::DriveStatus& s);
Json toJson(const msg::Trajectory& s);
Json toJson(const msg::SupervisorState& s);
Json toJson(const msg::SingularityStatus& s);
Json toJson(const msg::OperatorCommand& s);
Json toJson(const msg::ControllerStatus& s);

/// Indented "field: value" lines of a sample's JSON (nested structs indented, arrays inline).
std::string toText(const Json& sample);

template <class T>
struct TypeTag {
  using type = T;
};

/// Calls f(TypeTag<T>{}) with the IDL type T of the topic.
template <class F>
decltype(auto) visitTopicType(const TopicInfo& topic, F&& f) {
  const std::string n = topic.short_name;
  if (n == "joint_state") return f(TypeTag<msg::JointState>{});
  if (n == "ee_state") return f(TypeTag<msg::EndEffectorState>{});
  if (n == "drive_command") return f(TypeTag<msg::DriveCommand>{});
  if (n == "drive_status") return f(TypeTag<msg::DriveStatus>{});
  if (n == "trajectory") return f(TypeTag<msg::Trajectory>{});
  if (n == "supervisor_state") return f(TypeTag<msg::SupervisorState>{});
  if (n == "singularity") return f(TypeTag<msg::SingularityStatus>{});
  if (n == "operator_command") return f(TypeTag<msg::OperatorCommand>{});
  return f(TypeTag<msg::ControllerStatus>{});
}

}  // namespace pkm::stack_client
