#pragma once
// A Fast DDS statistics monitor, as Fast DDS Monitor reads the stack (issue 13): a participant
// of its own with Fast DDS's statistics types that subscribes to the _fastdds_statistics_*
// topics (STATISTICS_DATAREADER_QOS) and learns from discovery which topic each endpoint GUID
// of a history-latency sample belongs to. Used by test_dds_statistics and by the process
// statistics_monitor (a monitor attached to a running stack, for measurements).

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/statistics/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/statistics/topic_names.hpp>

#include <typesPubSubTypes.h>  // fastddsgen of Fast DDS's own statistics/types.idl

namespace pkm::test {

namespace stmon {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace st = eprosima::fastdds::statistics;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

inline std::string guidText(const std::uint8_t* prefix, const std::uint8_t* entity) {
  std::string s;
  char b[4];
  for (int i = 0; i < 12; ++i) {
    std::snprintf(b, sizeof b, "%02x", prefix[i]);
    s += b;
  }
  s += '|';
  for (int i = 0; i < 4; ++i) {
    std::snprintf(b, sizeof b, "%02x", entity[i]);
    s += b;
  }
  return s;
}
inline std::string guidText(const rtps::GUID_t& g) {
  return guidText(g.guidPrefix.value, g.entityId.value);
}
inline std::string guidText(const st::detail::GUID_s& g) {
  return guidText(g.guidPrefix().value().data(), g.entityId().value().data());
}
inline std::string prefixText(const rtps::GuidPrefix_t& p) {
  return guidText(p.value, rtps::c_EntityId_Unknown.value).substr(0, 24);
}
}  // namespace stmon

/// What one history-latency writer -> reader pair delivered to the monitor.
struct LatencyPair {
  std::string writer_topic, reader_topic;  // empty until discovered
  std::string reader_participant;          // its name, or GUID prefix until discovered
  long samples = 0;
  double first_s = -1;  // seconds after the monitor started
  float last_ns = 0;
};

// The participant's listener (discovery, StatusMask::none()) is also every reader's listener.
class StatisticsMonitor : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// all_topics: every _fastdds_statistics_* topic (as Fast DDS Monitor does), else the
  /// history latency only. reliable: Fast DDS's recommended statistics reader QoS (what Fast
  /// DDS Monitor uses), else best effort (see readerQos). The participant takes the profile
  /// pkm_participant of the loaded XML if there is one.
  StatisticsMonitor(int domain, const std::string& name, bool all_topics, bool reliable = false)
      : start_(std::chrono::steady_clock::now()), reliable_(reliable) {
    namespace fdds = stmon::fdds;
    namespace st = stmon::st;
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos;
    if (factory->get_participant_qos_from_profile("pkm_participant", pqos) !=
        stmon::ReturnCode::RETCODE_OK) {
      pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    }
    pqos.name(name);
    participant_ = factory->create_participant(domain, pqos, this, fdds::StatusMask::none());
    if (participant_ == nullptr) {
      error_ = "cannot create the monitor's participant";
      return;
    }
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    add<st::WriterReaderDataPubSubType>(st::HISTORY_LATENCY_TOPIC);
    if (all_topics) {
      add<st::Locator2LocatorDataPubSubType>(st::NETWORK_LATENCY_TOPIC);
      add<st::EntityDataPubSubType>(st::PUBLICATION_THROUGHPUT_TOPIC);
      add<st::EntityDataPubSubType>(st::SUBSCRIPTION_THROUGHPUT_TOPIC);
      add<st::Entity2LocatorTrafficPubSubType>(st::RTPS_SENT_TOPIC);
      add<st::Entity2LocatorTrafficPubSubType>(st::RTPS_LOST_TOPIC);
      for (const char* t : {st::RESENT_DATAS_TOPIC, st::HEARTBEAT_COUNT_TOPIC,
                            st::ACKNACK_COUNT_TOPIC, st::NACKFRAG_COUNT_TOPIC, st::GAP_COUNT_TOPIC,
                            st::DATA_COUNT_TOPIC, st::PDP_PACKETS_TOPIC, st::EDP_PACKETS_TOPIC}) {
        add<st::EntityCountPubSubType>(t);
      }
      add<st::DiscoveryTimePubSubType>(st::DISCOVERY_TOPIC);
      add<st::SampleIdentityCountPubSubType>(st::SAMPLE_DATAS_TOPIC);
      add<st::PhysicalDataPubSubType>(st::PHYSICAL_DATA_TOPIC);
    }
    // The readers last: their listener (this) reads types_, complete from here on.
    for (fdds::Topic* topic : topics_) {
      if (subscriber_->create_datareader(topic, readerQos(), this) == nullptr) {
        error_ += " no reader of " + topic->get_name();
      }
    }
  }
  ~StatisticsMonitor() override {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    stmon::fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  StatisticsMonitor(const StatisticsMonitor&) = delete;
  StatisticsMonitor& operator=(const StatisticsMonitor&) = delete;

  /// Empty if every reader exists, else what failed.
  const std::string& error() const { return error_; }

  /// The pairs heard so far, keyed "writer GUID > reader GUID", topics resolved as far as
  /// discovery has told them.
  std::map<std::string, LatencyPair> pairs() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [key, pair] : pairs_) {
      const auto sep = key.find('>');
      const std::string w = key.substr(0, sep), r = key.substr(sep + 1);
      if (const auto it = writer_topic_.find(w); it != writer_topic_.end()) {
        pair.writer_topic = it->second;
      }
      if (const auto it = reader_topic_.find(r); it != reader_topic_.end()) {
        pair.reader_topic = it->second;
      }
      const auto n = participant_name_.find(r.substr(0, 24));
      pair.reader_participant = n == participant_name_.end() ? r.substr(0, 24) : n->second;
    }
    return pairs_;
  }

  /// Samples of every statistics topic received so far.
  long samplesOf(const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = counts_.find(topic);
    return it == counts_.end() ? 0 : it->second;
  }

  double secondsSinceStart() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  void on_participant_discovery(stmon::fdds::DomainParticipant*,
                                stmon::rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    participant_name_[stmon::prefixText(info.info.m_guid.guidPrefix)] =
        info.info.m_participantName.to_string();
  }
  void on_publisher_discovery(stmon::fdds::DomainParticipant*,
                              stmon::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writer_topic_[stmon::guidText(info.info.guid())] = info.info.topicName().to_string();
  }
  void on_subscriber_discovery(stmon::fdds::DomainParticipant*,
                               stmon::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    reader_topic_[stmon::guidText(info.info.guid())] = info.info.topicName().to_string();
  }

  void on_data_available(stmon::fdds::DataReader* reader) override {
    const std::string topic = reader->get_topicdescription()->get_name();
    stmon::fdds::SampleInfo info;
    if (topic == stmon::st::HISTORY_LATENCY_TOPIC) {
      stmon::st::WriterReaderData d;
      while (reader->take_next_sample(&d, &info) == stmon::ReturnCode::RETCODE_OK) {
        if (!info.valid_data) continue;
        const std::string key =
            stmon::guidText(d.writer_guid()) + ">" + stmon::guidText(d.reader_guid());
        const double t = secondsSinceStart();
        std::lock_guard<std::mutex> lock(mutex_);
        ++counts_[topic];
        LatencyPair& p = pairs_[key];
        if (p.samples++ == 0) p.first_s = t;
        p.last_ns = d.data();
      }
      return;
    }
    // Any other statistics topic: counted, not kept (a loan-free take into scratch memory).
    const stmon::fdds::TypeSupport& type = types_.at(topic);
    void* scratch = type->createData();
    long n = 0;
    while (reader->take_next_sample(scratch, &info) == stmon::ReturnCode::RETCODE_OK) {
      if (info.valid_data) ++n;
    }
    type->deleteData(scratch);
    std::lock_guard<std::mutex> lock(mutex_);
    counts_[topic] += n;
  }

 private:
  template <typename PubSubType>
  void add(const char* topic_name) {
    namespace fdds = stmon::fdds;
    // One TypeSupport per type name, kept here: several topics share a type (EntityCount),
    // and register_type() keeps only the first support of a name.
    fdds::TypeSupport support(new PubSubType());
    for (const auto& [topic, known] : types_) {
      if (known.get_type_name() == support.get_type_name()) support = known;
    }
    types_.emplace(topic_name, support);
    if (support.register_type(participant_) != stmon::ReturnCode::RETCODE_OK) {
      error_ += std::string(" cannot register the type of ") + topic_name;
      return;
    }
    fdds::Topic* topic =
        participant_->create_topic(topic_name, support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) {
      error_ += std::string(" no topic ") + topic_name;
      return;
    }
    topics_.push_back(topic);
  }

  // Best effort by default. The statistics writers (pull mode, keep-last per writer -> reader
  // pair) send a reliable reader only what it requests after a heartbeat (1 s), at most 256
  // sequence numbers per request (the ACKNACK bitmap), and a reliable reader delivers in
  // order, from the heartbeat's first sequence number: the oldest sample the writer keeps,
  // the oldest of its slowest pair (a 10 Hz pair's 100 samples reach back 10 s, a pair whose
  // writer wrote once back to the start), while a service with three 1 kHz readers writes
  // 3 000 a second. Measured on a lock-step stack: a reliable monitor attached 20 s after
  // start heard no 1 kHz pair of the gateway or the supervisor within 6 s (3 of 3 tries; the
  // cause of this test's failure in CI, where the monitor came late under load), one attached
  // 1000 cycles after READY did (3 of 3). Fast DDS sends every new sample at once to a
  // best-effort reader, pull mode or not (StatefulWriter::unsent_change_added_to_history): a
  // best-effort monitor attached 20 s after start heard all 9 pairs within 0.05 s. Volatile:
  // a best-effort reader wants no history.
  // No limit on instances either: every writer -> reader pair (every entity, for the
  // counters) is an instance and no statistics writer disposes one, so with Fast DDS's
  // default resource limits (10 instances) a reader keeps the first 10 pairs it hears and
  // drops every sample of the others, silently (a stack of four services has 9 or more).
  stmon::fdds::DataReaderQos readerQos() const {
    stmon::fdds::DataReaderQos q = stmon::st::dds::STATISTICS_DATAREADER_QOS;
    if (!reliable_) {
      q.reliability().kind = stmon::fdds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = stmon::fdds::VOLATILE_DURABILITY_QOS;
    }
    q.resource_limits().max_instances = 0;  // unlimited
    q.resource_limits().max_samples = 0;    // unlimited (100 per instance: the history depth)
    q.resource_limits().max_samples_per_instance = 100;
    return q;
  }

  const std::chrono::steady_clock::time_point start_;
  const bool reliable_;
  stmon::fdds::DomainParticipant* participant_ = nullptr;
  stmon::fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, stmon::fdds::TypeSupport> types_;  // by topic name
  std::vector<stmon::fdds::Topic*> topics_;
  std::string error_;
  std::mutex mutex_;
  std::map<std::string, std::string> participant_name_, writer_topic_, reader_topic_;
  std::map<std::string, LatencyPair> pairs_;
  std::map<std::string, long> counts_;
};

}  // namespace pkm::test
