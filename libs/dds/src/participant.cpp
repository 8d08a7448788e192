#include "pkm/dds/participant.hpp"

#include <cstdlib>
#include <filesystem>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/statistics/topic_names.hpp>

#include "type_registry.hpp"

namespace pkm::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string defaultProfilesFile() {
  if (const char* env = std::getenv("PKM_DDS_PROFILES"); env != nullptr && *env != '\0') {
    return env;
  }
  return PKM_DEFAULT_PROFILES;
}

std::string defaultParticipantProfile() {
  if (const char* env = std::getenv("PKM_DDS_PARTICIPANT"); env != nullptr && *env != '\0') {
    return env;
  }
  return "pkm_participant";
}

namespace {
int domainFrom(int requested) {
  if (requested >= 0) return requested;
  if (const char* env = std::getenv("PKM_DDS_DOMAIN"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long d = std::strtol(env, &end, 10);
    if (*end != '\0' || d < 0 || d > 232) {
      throw DdsError("PKM_DDS_DOMAIN='" + std::string(env) + "' is not a domain id 0..232");
    }
    return static_cast<int>(d);
  }
  return 0;
}

bool statisticsFrom(bool requested) {
  if (requested) return true;
  const char* env = std::getenv("PKM_DDS_STATISTICS");
  if (env == nullptr || *env == '\0' || std::string(env) == "0") return false;
  if (std::string(env) == "1") return true;
  throw DdsError("PKM_DDS_STATISTICS='" + std::string(env) + "' is not 0 or 1");
}

// Fast DDS statistics (what Fast DDS Monitor shows): the participant property
// "fastdds.statistics" names the statistics DataWriters to create, ';'-separated. All of them:
// latencies, throughput, sent / lost / resent data, protocol counters, discovery.
void enableStatistics(DomainParticipantQos& qos) {
  namespace st = eprosima::fastdds::statistics;
  std::string topics;
  for (const char* t :
       {st::HISTORY_LATENCY_TOPIC, st::NETWORK_LATENCY_TOPIC, st::PUBLICATION_THROUGHPUT_TOPIC,
        st::SUBSCRIPTION_THROUGHPUT_TOPIC, st::RTPS_SENT_TOPIC, st::RTPS_LOST_TOPIC,
        st::RESENT_DATAS_TOPIC, st::HEARTBEAT_COUNT_TOPIC, st::ACKNACK_COUNT_TOPIC,
        st::NACKFRAG_COUNT_TOPIC, st::GAP_COUNT_TOPIC, st::DATA_COUNT_TOPIC, st::PDP_PACKETS_TOPIC,
        st::EDP_PACKETS_TOPIC, st::DISCOVERY_TOPIC, st::SAMPLE_DATAS_TOPIC,
        st::PHYSICAL_DATA_TOPIC}) {
    topics += (topics.empty() ? "" : ";") + std::string(t);
  }
  qos.properties().properties().emplace_back("fastdds.statistics", topics);
}
}  // namespace

Participant::Participant(const ParticipantOptions& options)
    : profiles_file_(options.profiles_file.empty() ? defaultProfilesFile() : options.profiles_file),
      domain_(domainFrom(options.domain)) {
  if (!std::filesystem::is_regular_file(profiles_file_)) {
    throw DdsError(profiles_file_ + ": DDS profiles file not found");
  }
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profiles_file_) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file_ +
                   ": the Fast DDS XML profiles do not load (see the XML "
                   "parser's message above)");
  }
  DomainParticipantQos qos;
  const std::string profile = options.participant_profile.empty() ? defaultParticipantProfile()
                                                                  : options.participant_profile;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file_ + ": no participant profile '" + profile + "'");
  }
  if (!options.name.empty()) qos.name(options.name);
  if (statisticsFrom(options.statistics)) enableStatistics(qos);
  registerTypes();  // before discovery threads exist (see topics.cpp)
  participant_ = factory->create_participant(static_cast<DomainId_t>(domain_), qos);
  if (participant_ == nullptr) throw DdsError("cannot create the DDS participant");
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw DdsError("cannot create the DDS publisher / subscriber");
  }
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

Topic* Participant::topic(const std::string& name, const TypeSupport& type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).empty()) {
    TypeSupport t = type;
    if (t.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register DDS type " + type.get_type_name());
    }
  }
  Topic* topic = participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("cannot create DDS topic " + name);
  topics_[name] = topic;
  return topic;
}

void Participant::requireWriterProfile(const std::string& profile) const {
  DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file_ + ": no data_writer profile '" + profile + "'");
  }
}

void Participant::requireReaderProfile(const std::string& profile) const {
  DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file_ + ": no data_reader profile '" + profile + "'");
  }
}

}  // namespace pkm::dds
