#include "mcap_recording.hpp"

#include <stdexcept>

#include "dds_message_json.hpp"
#include "pkm/dds/raw_endpoint.hpp"
#include "pkm_idl_text.hpp"

namespace pkm::cli {

const char* pkmIdlText() {
  return kPkmIdlText;
}

Recording readRecording(const std::string& path) {
  Recording r;
  try {
    r.file = mcap::readFile(path);
  } catch (const mcap::McapError& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  for (const auto& c : r.file.channels) {
    // The topic as pkm knows it: the metadata pkm record writes, else the channel's topic.
    const auto meta = c.metadata.find(kMetaPkmTopic);
    const std::string name = meta != c.metadata.end() ? meta->second : c.topic;
    const TopicInfo* topic = nullptr;
    for (const auto& t : topicTable()) {
      if (name == t.name) topic = &t;
    }
    const std::string what = path + ": channel " + std::to_string(c.id) + " '" + c.topic + "'";
    if (topic == nullptr)
      throw std::runtime_error(what + " is not a pkm topic (not a pkm recording)");
    if (c.message_encoding != "cdr") {
      throw std::runtime_error(what + " has message encoding '" + c.message_encoding +
                               "', pkm records 'cdr'");
    }
    const mcap::Schema* s = r.file.schema(c.schema_id);
    if (s == nullptr || s->encoding != "omgidl" || s->name != topic->type) {
      throw std::runtime_error(what + " does not carry the omgidl schema " + topic->type);
    }
    if (r.topic_of_channel.size() <= c.id) r.topic_of_channel.resize(c.id + 1u, nullptr);
    r.topic_of_channel[c.id] = topic;
  }
  // Every sample decodes as its topic's type (a CRC guards the bytes, this their meaning).
  for (std::size_t i = 0; i < r.file.messages.size(); ++i) {
    const mcap::Message& m = r.file.messages[i];
    const TopicInfo& t = *r.topicOf(m.channel_id);
    const bool ok = visitTopicType(t, [&](auto tag) {
      typename decltype(tag)::type sample;
      return dds::decode(m.data.data(), m.data.size(), sample);
    });
    if (!ok) {
      throw std::runtime_error(path + ": message " + std::to_string(i) + " on " + t.name +
                               " is not a valid CDR " + t.type);
    }
  }
  return r;
}

}  // namespace pkm::cli
