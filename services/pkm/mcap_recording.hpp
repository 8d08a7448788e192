#pragma once
// pkm recordings in MCAP (pkm record / replay / plot): one omgidl schema per IDL type (the
// text of idl/pkm_msgs.idl, named by the type's full name), one channel per topic with
// message encoding "cdr" (the serialized sample as Fast DDS sent it, encapsulation included).
// With ROS 2 names: one ros2msg schema per message of idl/ros2/pkm instead (same CDR), and
// the channels named as ROS 2 topics (/pkm/ee_state), as rosbag2 records them.

#include <string>
#include <vector>

#include "dds_topic_table.hpp"
#include "pkm/mcap/reader.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

/// The text of idl/pkm_msgs.idl, embedded at build time.
const char* pkmIdlText();

/// A ros2msg schema (MCAP's well-known schema encoding for ROS 2): the name of the ROS 2
/// message ("pkm/msg/EndEffectorState") and its .msg text from idl/ros2/pkm, followed by the
/// .msg text of every message it uses, each after the line of 80 '=' and "MSG: pkm/Name"
/// (what rosbag2 writes and Foxglove reads).
struct Ros2MsgSchema {
  std::string name;
  std::string text;
};
/// For the IDL type `idl_type` ("pkm::msg::EndEffectorState"); throws std::runtime_error if
/// the interface package has no such message.
Ros2MsgSchema ros2MsgSchema(const std::string& idl_type);

/// The ROS 2 topic name of a pkm topic: "/pkm/ee_state" for "pkm/ee_state" (what rosbag2
/// names a channel; on the wire it is rt/pkm/ee_state).
std::string ros2ChannelTopic(const std::string& pkm_topic);

/// Channel metadata keys pkm record writes.
inline constexpr const char* kMetaPkmTopic = "pkm_topic";      ///< "pkm/ee_state"
inline constexpr const char* kMetaDdsType = "dds_type";        ///< type name on the wire
inline constexpr const char* kMetaQosProfile = "qos_profile";  ///< reader profile recorded with

/// A validated recording: every channel is a pkm topic with its pkm schema.
struct Recording {
  mcap::File file;
  /// topic of each channel, by channel id (nullptr: no such channel)
  std::vector<const TopicInfo*> topic_of_channel;
  const TopicInfo* topicOf(std::uint16_t channel_id) const {
    return channel_id < topic_of_channel.size() ? topic_of_channel[channel_id] : nullptr;
  }
};

/// Reads and validates `path` as a pkm recording (the MCAP file as a whole, then that every
/// channel is a pkm topic, CDR-encoded, with the omgidl or ros2msg schema of its type). Throws
/// std::runtime_error with one line naming the file and the reason.
Recording readRecording(const std::string& path);

}  // namespace pkm::cli
