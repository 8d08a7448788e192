// A Fast DDS 2.9 tool that has no pkm types compiled in (Fast DDS Monitor, a generic spy): it
// links Fast DDS only. It joins the domain and waits until it has discovered a writer of every
// given topic. Fast DDS 2.9 builds a DynamicType from every complete TypeObject that endpoint
// discovery carries, on its discovery thread, and with pkm's types that segfaults inside
// TypeObjectFactory (JointState, DriveStatus: sequences of an enum) unless the process has
// registered the types first; so the probe also reports any type information it was sent.
//
//   fastdds_typeless_probe DOMAIN PROFILES_XML TIMEOUT_S TOPIC...
//
// Exit 0 when every topic has a writer and no TypeObject / TypeInformation came; 1 otherwise,
// naming what is missing or what came.

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace {

using namespace eprosima::fastdds::dds;
namespace types = eprosima::fastrtps::types;
using eprosima::fastrtps::types::ReturnCode_t;

class Watcher : public DomainParticipantListener {
 public:
  explicit Watcher(std::set<std::string> topics) : missing_(std::move(topics)) {}

  void on_publisher_discovery(DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    missing_.erase(info.info.topicName().to_string());
    if (info.info.has_type_id() || info.info.has_type() || info.info.has_type_information()) {
      typed_.insert(info.info.topicName().to_string());
    }
    cv_.notify_all();
  }
  void on_type_discovery(DomainParticipant*, const eprosima::fastrtps::rtps::SampleIdentity&,
                         const eprosima::fastrtps::string_255& topic, const types::TypeIdentifier*,
                         const types::TypeObject*, types::DynamicType_ptr) override {
    std::lock_guard<std::mutex> lock(mutex_);
    typed_.insert(topic.to_string());
  }
  void on_type_information_received(DomainParticipant*, const eprosima::fastrtps::string_255 topic,
                                    const eprosima::fastrtps::string_255,
                                    const types::TypeInformation&) override {
    std::lock_guard<std::mutex> lock(mutex_);
    typed_.insert(topic.to_string());
  }

  bool wait(std::chrono::steady_clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, until, [&] { return missing_.empty(); });
  }
  std::set<std::string> missing() {
    std::lock_guard<std::mutex> lock(mutex_);
    return missing_;
  }
  std::set<std::string> typed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return typed_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::set<std::string> missing_;
  std::set<std::string> typed_;  // topics whose discovery data carried type information
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: fastdds_typeless_probe DOMAIN PROFILES_XML TIMEOUT_S TOPIC...\n");
    return 2;
  }
  const double timeout_s = std::atof(argv[3]);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(argv[2]) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "fastdds_typeless_probe: %s: profiles do not load\n", argv[2]);
    return 1;
  }
  DomainParticipantQos qos;
  factory->get_participant_qos_from_profile("pkm_participant", qos);
  qos.name("fastdds_typeless_probe");
  Watcher watcher(std::set<std::string>(argv + 4, argv + argc));
  DomainParticipant* p = factory->create_participant(std::atoi(argv[1]), qos, &watcher);
  if (p == nullptr) return 1;
  const bool all = watcher.wait(until);
  factory->delete_participant(p);
  int rc = 0;
  if (!all) {
    std::fprintf(stderr, "fastdds_typeless_probe: no writer discovered in %.0f s for:", timeout_s);
    for (const auto& t : watcher.missing()) std::fprintf(stderr, " %s", t.c_str());
    std::fputc('\n', stderr);
    rc = 1;
  }
  if (const auto typed = watcher.typed(); !typed.empty()) {
    std::fprintf(stderr, "fastdds_typeless_probe: type information came with:");
    for (const auto& t : typed) std::fprintf(stderr, " %s", t.c_str());
    std::fputc('\n', stderr);
    rc = 1;
  }
  if (rc == 0) std::printf("discovered a writer of every topic, with type names only\n");
  return rc;
}
