#include "pkm/dds/topics.hpp"

#include <pkm_msgsPubSubTypes.h>
#include <pkm_msgsTypeObject.h>

#include <mutex>

#include <fastrtps/types/TypeObjectFactory.h>

#include "type_registry.hpp"

namespace pkm::dds {

#define PKM_MESSAGE_TYPE(T)                 \
  template <>                               \
  const char* MessageType<msg::T>::name() { \
    return "pkm::msg::" #T;                 \
  }

PKM_MESSAGE_TYPE(JointState)
PKM_MESSAGE_TYPE(EndEffectorState)
PKM_MESSAGE_TYPE(DriveCommand)
PKM_MESSAGE_TYPE(DriveStatus)
PKM_MESSAGE_TYPE(Trajectory)
PKM_MESSAGE_TYPE(SupervisorState)
PKM_MESSAGE_TYPE(SingularityStatus)
PKM_MESSAGE_TYPE(OperatorCommand)
PKM_MESSAGE_TYPE(ControllerStatus)
#undef PKM_MESSAGE_TYPE

void registerTypes() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerpkm_msgsTypes();  // XTypes TypeObjects of every pkm type
    // Fast DDS 2.9 builds a DynamicType from a discovered TypeObject on a discovery thread,
    // and that sometimes crashes inside TypeObjectFactory (seen about once in 36 service
    // starts; Fast-DDS issue #2926). Building each type once here, before any participant
    // exists, leaves the discovery threads nothing to build.
    auto* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
    for (const char* type :
         {"pkm::msg::CycleStamp", "pkm::msg::JointState", "pkm::msg::EndEffectorState",
          "pkm::msg::DriveCommand", "pkm::msg::DriveStatus", "pkm::msg::Trajectory",
          "pkm::msg::SupervisorState", "pkm::msg::SingularityStatus", "pkm::msg::OperatorCommand",
          "pkm::msg::ControllerStatus"}) {
      const auto* id = factory->get_type_identifier(type, true);
      if (id != nullptr)
        factory->build_dynamic_type(type, id, factory->get_type_object(type, true));
    }
  });
}

eprosima::fastdds::dds::TypeSupport makeTypeSupport(const std::string& name, bool ros2_names) {
  registerTypes();
  using eprosima::fastdds::dds::TopicDataType;
  TopicDataType* t = nullptr;
  if (name == "pkm::msg::JointState") t = new msg::JointStatePubSubType();
  if (name == "pkm::msg::EndEffectorState") t = new msg::EndEffectorStatePubSubType();
  if (name == "pkm::msg::DriveCommand") t = new msg::DriveCommandPubSubType();
  if (name == "pkm::msg::DriveStatus") t = new msg::DriveStatusPubSubType();
  if (name == "pkm::msg::Trajectory") t = new msg::TrajectoryPubSubType();
  if (name == "pkm::msg::SupervisorState") t = new msg::SupervisorStatePubSubType();
  if (name == "pkm::msg::SingularityStatus") t = new msg::SingularityStatusPubSubType();
  if (name == "pkm::msg::OperatorCommand") t = new msg::OperatorCommandPubSubType();
  if (name == "pkm::msg::ControllerStatus") t = new msg::ControllerStatusPubSubType();
  if (t == nullptr) throw DdsError("unknown pkm message type " + name);
  // Discovery carries type names only (README, "Other DDS tools"). Fast DDS 2.9 sends its
  // TypeInformation (PID 0x75) as plain XCDR1, but XTypes 1.3 defines it as a mutable struct in
  // XCDR2: Eclipse Cyclone DDS 0.10 rejects the whole endpoint ("pid 75 (TYPE_INFORMATION)
  // invalid") and never matches it. The older TypeObject (PID 0x72), which other vendors skip,
  // crashes Fast DDS 2.9 tools without the pkm types compiled in: they build a DynamicType
  // from it on a discovery thread and segfault in TypeObjectFactory on JointState's and
  // DriveStatus's sequences of an enum (tests/interop, fastdds_typeless_probe).
  t->auto_fill_type_object(false);
  t->auto_fill_type_information(false);
  // ROS 2 names: only the registered name changes (the generated code serialises the same
  // CDR). Set at run time, not with fastddsgen -typeros2, which would rename the types for
  // every build and make the switch a rebuild.
  if (ros2_names) t->setName(ros2TypeName(name).c_str());
  return eprosima::fastdds::dds::TypeSupport(t);
}

}  // namespace pkm::dds
