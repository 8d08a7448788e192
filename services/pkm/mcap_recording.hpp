#pragma once
// pkm recordings in MCAP (pkm record / replay / plot): one omgidl schema per IDL type (the
// text of idl/pkm_msgs.idl, named by the type's full name), one channel per topic with
// message encoding "cdr" (the serialized sample as Fast DDS sent it, encapsulation included).

#include <string>
#include <vector>

#include "dds_topic_table.hpp"
#include "pkm/mcap/reader.hpp"

namespace pkm::cli {

/// The text of idl/pkm_msgs.idl, embedded at build time.
const char* pkmIdlText();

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
/// channel is a pkm topic, CDR-encoded, with the omgidl schema of its type). Throws
/// std::runtime_error with one line naming the file and the reason.
Recording readRecording(const std::string& path);

}  // namespace pkm::cli
