// Fast DDS statistics of the running stack (issue 13): with --dds-statistics every service
// publishes the _fastdds_statistics_* topics that Fast DDS Monitor reads. This test reads them
// as such a tool does, with Fast DDS's statistics types, and finds the history-to-history
// latency of pkm/drive_command (the controller's writer -> the gateway's or the supervisor's
// reader), in lock-step and in real time, on the shipped profiles (best-effort drive_command;
// Fast DDS reports history latency on best-effort readers too). The statistics writers take
// deploy/dds/pkm-profiles.xml's GENERIC_STATISTICS_PROFILE; with Fast DDS's own default
// (pull mode, keep-last 10 per writer -> reader pair) a 1 kHz pair's samples were gone before
// a monitor's request reached them, and this test failed in 3 of 18 runs (60 s without one).

#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/statistics/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/statistics/topic_names.hpp>

#include <typesPubSubTypes.h>  // fastddsgen of Fast DDS's own statistics/types.idl

#include "private_network.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace st = eprosima::fastdds::statistics;

std::string guidText(const std::uint8_t* prefix, const std::uint8_t* entity) {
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
std::string guidText(const rtps::GUID_t& g) {
  return guidText(g.guidPrefix.value, g.entityId.value);
}
std::string guidText(const st::detail::GUID_s& g) {
  return guidText(g.guidPrefix().value().data(), g.entityId().value().data());
}
std::string prefixText(const rtps::GuidPrefix_t& p) {
  return guidText(p.value, rtps::c_EntityId_Unknown.value).substr(0, 24);
}

// What discovery tells about the stack: endpoint GUID -> topic, participant -> name.
class Discovered : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex);
    participant_name[prefixText(info.info.m_guid.guidPrefix)] =
        info.info.m_participantName.to_string();
  }
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex);
    writer_topic[guidText(info.info.guid())] = info.info.topicName().to_string();
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex);
    reader_topic[guidText(info.info.guid())] = info.info.topicName().to_string();
  }

  std::mutex mutex;
  std::map<std::string, std::string> participant_name, writer_topic, reader_topic;
};

struct Sample {
  std::string writer, reader;  // GUIDs
  float latency_ns;
};

class StackStatistics : public ::testing::TestWithParam<bool> {};  // lock-step?

TEST_P(StackStatistics, ReportsTheDriveCommandHistoryLatency) {
  Stack stack(PKM_RIG_CONFIG, GetParam());
  stack.setCommonArgs({"--dds-statistics"});
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pqos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("pkm_participant", pqos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  pqos.name("statistics-monitor-test");
  Discovered discovered;
  fdds::DomainParticipant* p = factory->create_participant(stack.domain(), pqos, &discovered);
  ASSERT_NE(p, nullptr);
  fdds::TypeSupport type(new st::WriterReaderDataPubSubType());
  ASSERT_EQ(type.register_type(p), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic =
      p->create_topic(st::HISTORY_LATENCY_TOPIC, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReader* reader = sub->create_datareader(topic, st::dds::STATISTICS_DATAREADER_QOS);
  ASSERT_NE(reader, nullptr);

  // Wait (bounded) for a latency sample of the drive_command writer -> reader pair. A sample
  // may come before discovery has told this participant its endpoints: it is kept and looked
  // at again on every round, until the deadline.
  bool found = false;
  float latency = 0;
  std::set<std::string> reporting;  // participants whose latency samples arrived
  std::vector<Sample> pending;      // samples whose endpoints are not discovered yet
  const auto until = std::chrono::steady_clock::now() + 60s;
  st::WriterReaderData d;
  fdds::SampleInfo info;
  while (!found && std::chrono::steady_clock::now() < until) {
    reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
    while (reader->take_next_sample(&d, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        pending.push_back({guidText(d.writer_guid()), guidText(d.reader_guid()), d.data()});
      }
    }
    std::lock_guard<std::mutex> lock(discovered.mutex);
    for (auto it = pending.begin(); it != pending.end() && !found;) {
      reporting.insert(it->reader.substr(0, 24));
      const auto w = discovered.writer_topic.find(it->writer);
      const auto r = discovered.reader_topic.find(it->reader);
      if (w == discovered.writer_topic.end() || r == discovered.reader_topic.end()) {
        ++it;  // not discovered yet
        continue;
      }
      if (w->second == "pkm/drive_command" && r->second == "pkm/drive_command") {
        found = true;
        latency = it->latency_ns;
      }
      it = pending.erase(it);
    }
  }
  std::string names;
  {
    std::lock_guard<std::mutex> lock(discovered.mutex);
    for (const auto& pr : reporting) {
      const auto n = discovered.participant_name.find(pr);
      names += " " + (n == discovered.participant_name.end() ? pr : n->second);
    }
  }
  p->delete_contained_entities();
  factory->delete_participant(p);
  ASSERT_TRUE(found) << "no history latency of pkm/drive_command on " << st::HISTORY_LATENCY_TOPIC
                     << "; latency samples came from:" << names << "\n"
                     << stack.logs();
  EXPECT_TRUE(std::isfinite(latency));
  EXPECT_GT(latency, 0.0f);
  std::printf(
      "statistics (%s): pkm/drive_command history-to-history latency %.0f ns; "
      "reporting:%s\n",
      GetParam() ? "lock-step" : "real time", static_cast<double>(latency), names.c_str());
}

INSTANTIATE_TEST_SUITE_P(Modes, StackStatistics, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return std::string(i.param ? "LockStep" : "RealTime");
                         });

}  // namespace
}  // namespace pkm::test

int main(int argc, char** argv) {
  return pkm::test::runAllTestsInPrivateNetwork(argc, argv);
}
