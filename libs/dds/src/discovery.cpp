// The builtin discovery of a listening participant (SPDP / SEDP), for `pkm topics --live`.

#include "pkm/dds/discovery.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "participant_qos.hpp"
#include "pkm/dds/participant.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::dds {

namespace {

using namespace eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

template <class T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string reliabilityName(eprosima::fastrtps::ReliabilityQosPolicyKind k) {
  return k == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS ? "reliable" : "best-effort";
}

std::string durabilityName(eprosima::fastrtps::DurabilityQosPolicyKind k) {
  switch (k) {
    case eprosima::fastrtps::VOLATILE_DURABILITY_QOS:
      return "volatile";
    case eprosima::fastrtps::TRANSIENT_LOCAL_DURABILITY_QOS:
      return "transient-local";
    case eprosima::fastrtps::TRANSIENT_DURABILITY_QOS:
      return "transient";
    case eprosima::fastrtps::PERSISTENT_DURABILITY_QOS:
      return "persistent";
  }
  return "?";
}

struct Endpoint {
  DiscoveredEndpoint e;
  std::string prefix;
};

class Listener : public DomainParticipantListener {
 public:
  void on_participant_discovery(DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard lock(mutex);
    const std::string prefix = str(info.info.m_guid.guidPrefix);
    if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      participants[prefix] = info.info.m_participantName.to_string();
    } else {
      participants.erase(prefix);
    }
  }
  void on_subscriber_discovery(DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    record(info.info, "reader", info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }
  void on_publisher_discovery(DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    record(info.info, "writer", info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }

  // A reader's or writer's proxy data (ReaderProxyData / WriterProxyData: the same accessors).
  template <class ProxyData>
  void record(const ProxyData& d, const char* kind, bool removed) {
    std::lock_guard lock(mutex);
    const std::string guid = str(d.guid());
    if (removed) {
      endpoints.erase(guid);
      return;
    }
    Endpoint& ep = endpoints[guid];
    ep.prefix = str(d.guid().guidPrefix);
    ep.e.kind = kind;
    ep.e.topic = d.topicName().to_string();
    ep.e.type = d.typeName().to_string();
    ep.e.reliability = reliabilityName(d.m_qos.m_reliability.kind);
    ep.e.durability = durabilityName(d.m_qos.m_durability.kind);
  }

  std::mutex mutex;
  std::map<std::string, std::string> participants;  // guid prefix -> name
  std::map<std::string, Endpoint> endpoints;        // guid -> endpoint
};

}  // namespace

DiscoverySnapshot discover(const dds::ParticipantOptions& options,
                           std::chrono::milliseconds duration) {
  const std::string& profiles_file = options.profiles_file;
  // Fast DDS 2.9 builds a DynamicType from the TypeObject of every endpoint it discovers;
  // without the pkm types registered first that crashes inside TypeObjectFactory.
  registerTypes();
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file + ": the Fast DDS XML profiles do not load");
  }
  DomainParticipantQos qos;
  const std::string profile = participantProfile(options);
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file + ": no participant profile '" + profile + "'");
  }
  qos.name(options.name);
  applyDiscovery(qos, options);
  applySecurity(qos, options);
  Listener listener;
  DomainParticipant* p =
      factory->create_participant(static_cast<DomainId_t>(options.domain), qos, &listener);
  if (p == nullptr) throw DdsError("cannot create the DDS participant");
  std::this_thread::sleep_for(duration);  // discovery runs on Fast DDS's threads
  p->set_listener(nullptr);
  factory->delete_participant(p);

  DiscoverySnapshot snap;
  std::lock_guard lock(listener.mutex);
  for (const auto& [prefix, name] : listener.participants)
    snap.participants.push_back({name, prefix});
  for (auto [guid, ep] : listener.endpoints) {
    const auto it = listener.participants.find(ep.prefix);
    ep.e.participant = it == listener.participants.end() ? "" : it->second;
    snap.endpoints.push_back(ep.e);
  }
  std::sort(snap.participants.begin(), snap.participants.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::sort(snap.endpoints.begin(), snap.endpoints.end(), [](const auto& a, const auto& b) {
    return std::tie(a.topic, a.kind, a.participant) < std::tie(b.topic, b.kind, b.participant);
  });
  return snap;
}

}  // namespace pkm::dds
