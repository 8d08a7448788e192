#include "mcap_recording.hpp"

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dds_message_json.hpp"
#include "pkm/dds/raw_endpoint.hpp"
#include "pkm_idl_text.hpp"
#include "pkm_ros2_msg_text.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

const char* pkmIdlText() {
  return kPkmIdlText;
}

namespace {

const char* ros2MsgText(const std::string& name) {
  for (const auto& [n, text] : kPkmRos2Msgs) {
    if (name == n) return text;
  }
  return nullptr;
}

bool isRos2Primitive(const std::string& type) {
  static const std::set<std::string> primitives = {
      "bool",   "byte",  "char",   "float32", "float64", "int8",   "uint8",  "int16",
      "uint16", "int32", "uint32", "int64",   "uint64",  "string", "wstring"};
  return primitives.count(type) != 0;
}

// The messages a .msg text uses as field types ("CycleStamp", "pkm/CycleStamp" or
// "pkm/msg/CycleStamp"), in order of first use.
std::vector<std::string> usedMessages(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string type;
    if (!(words >> type)) continue;
    type = type.substr(0, type.find_first_of("[<"));  // float64[<=16], string<=32
    if (isRos2Primitive(type)) continue;              // constants are primitives too
    if (const auto slash = type.rfind('/'); slash != std::string::npos) {
      type = type.substr(slash + 1);
    }
    if (std::find(out.begin(), out.end(), type) == out.end()) out.push_back(type);
  }
  return out;
}

}  // namespace

Ros2MsgSchema ros2MsgSchema(const std::string& idl_type) {
  const std::string base = idl_type.substr(idl_type.rfind(':') + 1);  // after "pkm::msg::"
  const char* text = ros2MsgText(base);
  if (text == nullptr) {
    throw std::runtime_error("the ROS 2 interface package idl/ros2/pkm has no message " + base);
  }
  Ros2MsgSchema schema{"pkm/msg/" + base, text};
  // Dependencies, depth first, each once.
  std::vector<std::string> done = {base};
  std::vector<std::string> todo = usedMessages(text);
  while (!todo.empty()) {
    const std::string m = todo.front();
    todo.erase(todo.begin());
    if (std::find(done.begin(), done.end(), m) != done.end()) continue;
    const char* dep = ros2MsgText(m);
    if (dep == nullptr) {
      throw std::runtime_error("idl/ros2/pkm: message " + base + " uses " + m +
                               ", which the package does not have");
    }
    done.push_back(m);
    if (!schema.text.empty() && schema.text.back() != '\n') schema.text += '\n';
    schema.text += std::string(80, '=') + "\nMSG: pkm/" + m + "\n" + dep;
    const auto more = usedMessages(dep);
    todo.insert(todo.begin(), more.begin(), more.end());
  }
  return schema;
}

std::string ros2ChannelTopic(const std::string& pkm_topic) {
  return "/" + pkm_topic;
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
    const bool omgidl = s != nullptr && s->encoding == "omgidl" && s->name == topic->type;
    const bool ros2msg =
        s != nullptr && s->encoding == "ros2msg" && s->name == ros2MsgSchema(topic->type).name;
    if (!omgidl && !ros2msg) {
      throw std::runtime_error(what + " does not carry the omgidl schema " + topic->type +
                               " (nor its ros2msg schema)");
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
