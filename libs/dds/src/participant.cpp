#include "pkm/dds/participant.hpp"
#include "participant_qos.hpp"

#include <arpa/inet.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/statistics/dds/domain/DomainParticipant.hpp>
#include <fastdds/statistics/topic_names.hpp>

#include "pkm/dds/security.hpp"
#include "type_registry.hpp"

namespace pkm::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
namespace rtps = eprosima::fastrtps::rtps;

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

std::string participantProfile(const ParticipantOptions& options) {
  if (!options.participant_profile.empty()) return options.participant_profile;
  if (const char* env = std::getenv("PKM_DDS_PARTICIPANT"); env != nullptr && *env != '\0') {
    return env;
  }
  return resolveSecurity(options).dir.empty() ? "pkm_participant" : "pkm_participant_secured";
}

std::vector<DiscoveryServerAddress> parseDiscoveryServers(const std::string& text,
                                                          const std::string& what) {
  auto fail = [&](const std::string& why) -> DdsError {
    return DdsError(what + ": '" + text + "' is not a discovery server list IP:PORT[;IP:PORT] (" +
                    why + ")");
  };
  std::vector<DiscoveryServerAddress> out;
  std::size_t begin = 0;
  int id = 0;
  while (true) {
    const std::size_t end = text.find(';', begin);
    const std::string entry = text.substr(begin, end == std::string::npos ? end : end - begin);
    if (!entry.empty()) {
      DiscoveryServerAddress a;
      a.id = id;
      const std::size_t colon = entry.find(':');
      a.ip = entry.substr(0, colon);
      in_addr addr{};
      if (inet_pton(AF_INET, a.ip.c_str(), &addr) != 1) {
        throw fail("'" + a.ip + "' is not an IPv4 address");
      }
      if (colon != std::string::npos) {
        const std::string port = entry.substr(colon + 1);
        char* stop = nullptr;
        const long p = std::strtol(port.c_str(), &stop, 10);
        if (port.empty() || *stop != '\0' || p < 1 || p > 65535) {
          throw fail("'" + port + "' is not a UDP port 1..65535");
        }
        a.port = static_cast<int>(p);
      }
      out.push_back(a);
    }
    if (end == std::string::npos) break;
    begin = end + 1;
    if (++id > 255) throw fail("more than 256 positions");
  }
  if (out.empty()) throw fail("no address");
  return out;
}

std::string defaultDiscoveryServers(std::string* source) {
  for (const char* name : {"PKM_DISCOVERY_SERVER", "ROS_DISCOVERY_SERVER"}) {
    if (const char* env = std::getenv(name); env != nullptr && *env != '\0') {
      if (source != nullptr) *source = name;
      return env;
    }
  }
  if (source != nullptr) source->clear();
  return "";
}

// Records which participants (by GUID prefix) discovery has announced, to tell which
// Discovery Servers have answered. Discovery callbacks are not subject to the status mask.
struct Participant::DiscoveryWatch : public DomainParticipantListener {
  void on_participant_discovery(DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    std::ostringstream prefix;
    prefix << info.info.m_guid.guidPrefix;
    std::lock_guard lock(mutex);
    if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      present.insert(prefix.str());
    } else {
      present.erase(prefix.str());
    }
  }
  mutable std::mutex mutex;
  std::set<std::string> present;
};

DiscoveryServerSetup applyDiscoveryServers(DomainParticipantQos& qos,
                                           const ParticipantOptions& options) {
  // The option, else $PKM_DISCOVERY_SERVER, else $ROS_DISCOVERY_SERVER. A participant that is
  // not SIMPLE is left alone by Fast DDS's own ROS_DISCOVERY_SERVER handling (which would
  // make every participant a plain CLIENT, blind to the endpoints a monitor needs).
  DiscoveryServerSetup setup;
  std::string source =
      options.discovery_source.empty() ? "--discovery-server" : options.discovery_source;
  std::string text = options.discovery_servers;
  if (text.empty()) text = defaultDiscoveryServers(&source);
  if (text.empty()) return setup;
  setup.source = source;
  const std::vector<DiscoveryServerAddress> servers = parseDiscoveryServers(text, source);
  auto& config = qos.wire_protocol().builtin.discovery_config;
  config.discoveryProtocol = options.discovery_role == DiscoveryRole::kSuperClient
                                 ? rtps::DiscoveryProtocol_t::SUPER_CLIENT
                                 : rtps::DiscoveryProtocol_t::CLIENT;
  config.m_DiscoveryServers.clear();
  for (const DiscoveryServerAddress& a : servers) {
    // Server id i: the GUID prefix `fastdds discovery -i i` gives its server; UDPv4 unicast.
    rtps::RemoteServerAttributes server;
    if (!rtps::get_server_client_default_guidPrefix(a.id, server.guidPrefix)) {
      throw DdsError(source + ": no Discovery Server GUID prefix for server id " +
                     std::to_string(a.id));
    }
    rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(locator, a.ip);
    locator.port = static_cast<std::uint32_t>(a.port);
    server.metatrafficUnicastLocatorList.push_back(locator);
    config.m_DiscoveryServers.push_back(server);
    std::ostringstream prefix;
    prefix << server.guidPrefix;
    setup.prefixes.push_back(prefix.str());
    setup.descriptions.push_back("server " + std::to_string(a.id) + " at " + a.ip + ":" +
                                 std::to_string(a.port));
  }
  return setup;
}

std::vector<std::string> parsePeers(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(';', begin);
    const std::string entry = text.substr(begin, end == std::string::npos ? end : end - begin);
    if (!entry.empty()) {
      in_addr addr{};
      if (inet_pton(AF_INET, entry.c_str(), &addr) != 1) {
        throw DdsError(what + ": '" + text + "' is not a peer list IP[;IP] ('" + entry +
                       "' is not an IPv4 address)");
      }
      out.push_back(entry);
    }
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  if (out.empty())
    throw DdsError(what + ": '" + text + "' is not a peer list IP[;IP] (no address)");
  return out;
}

std::string defaultPeers() {
  const char* env = std::getenv("PKM_DDS_PEERS");
  return env == nullptr ? "" : env;
}

namespace {

// The unicast initial peers: each address stands for the metatraffic unicast ports of
// participant ids 0..31 on that host (RTPS 2.2 9.6.1.1: 7400 + 250 domain + 10 + 2 id), which
// is the UDPv4 transport's maxInitialPeersRange: the transports get a copy with 32 (Fast DDS's
// default is 4, fewer than one host's pkm participants).
void applyPeers(DomainParticipantQos& qos, const ParticipantOptions& options) {
  std::string what = "ParticipantOptions::peers";
  std::string text = options.peers;
  if (text.empty()) {
    text = defaultPeers();
    what = "PKM_DDS_PEERS";
  }
  if (text.empty()) return;
  auto& builtin = qos.wire_protocol().builtin;
  for (const std::string& ip : parsePeers(text, what)) {
    rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(locator, ip);
    builtin.initialPeersList.push_back(locator);
  }
  for (auto& t : qos.transport().user_transports) {
    if (auto* udp = dynamic_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get());
        udp != nullptr && udp->maxInitialPeersRange < 32) {
      auto copy = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
      copy->maxInitialPeersRange = 32;
      t = copy;
    }
  }
}

}  // namespace

DiscoveryServerSetup applyDiscovery(DomainParticipantQos& qos, const ParticipantOptions& options) {
  applyPeers(qos, options);
  DiscoveryServerSetup servers = applyDiscoveryServers(qos, options);
  if (!servers.descriptions.empty() && !resolveSecurity(options).dir.empty()) {
    throw DdsError(servers.source +
                   " with DDS Security: Fast DDS 2.9.1 has no secure Discovery Server "
                   "(secured clients of one discover nothing; it came in 2.10): list the hosts "
                   "as unicast peers instead (PKM_DDS_PEERS=IP;IP, deploy/security/README.md)");
  }
  return servers;
}

std::string securedMulticastWarning(const DomainParticipantQos& qos,
                                    const ParticipantOptions& options) {
  if (resolveSecurity(options).dir.empty()) return "";
  const auto& builtin = qos.wire_protocol().builtin;
  if (builtin.discovery_config.discoveryProtocol != rtps::DiscoveryProtocol_t::SIMPLE) return "";
  // Fast DDS adds its default metatraffic multicast locator when the profile sets neither list.
  const bool multicast = !builtin.metatrafficMulticastLocatorList.empty() ||
                         builtin.metatrafficUnicastLocatorList.empty();
  if (!multicast) return "";
  return "warning: participant profile '" + participantProfile(options) +
         "' discovers over multicast with DDS Security: Fast DDS 2.9.1 can leave a pair of "
         "participants unauthenticated for good (use pkm_participant_secured and PKM_DDS_PEERS; "
         "deploy/dds/pkm-profiles.xml)";
}

SecuritySetting resolveSecurity(const ParticipantOptions& options) {
  SecuritySetting s;
  s.dir = options.security_dir.empty() ? defaultSecurityDir() : options.security_dir;
  if (s.dir.empty()) return s;
  s.identity = options.identity;
  if (s.identity.empty()) s.identity = defaultIdentity();
  if (s.identity.empty()) s.identity = options.default_identity;
  return s;
}

std::string securityNotice(const ParticipantOptions& options) {
  const SecuritySetting s = resolveSecurity(options);
  if (s.dir.empty()) {
    return "DDS Security off: unsecured participant (no --security DIR, no $PKM_SECURITY)";
  }
  return "DDS Security on: identity '" + s.identity + "' from " + s.dir;
}

// The builtin plugins of Fast DDS 2.9 (PKI-DH, Access-Permissions, AES-GCM-GMAC) on the files
// of a make-pki.sh directory, checked first (checkSecurityFiles: one line per bad file).
std::string applySecurity(DomainParticipantQos& qos, const ParticipantOptions& options) {
  const SecuritySetting security = resolveSecurity(options);
  if (security.dir.empty()) return "";
  const SecurityFiles f = securityFiles(security.dir, security.identity);
  checkSecurityFiles(f);
  auto& p = qos.properties().properties();
  auto uri = [](const std::string& file) { return "file://" + file; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return security.identity;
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

// A switch variable: unset, empty or 0 off, 1 on; anything else is an error naming it.
bool switchFrom(bool requested, const char* variable) {
  if (requested) return true;
  const char* env = std::getenv(variable);
  if (env == nullptr || *env == '\0' || std::string(env) == "0") return false;
  if (std::string(env) == "1") return true;
  throw DdsError(std::string(variable) + "='" + env + "' is not 0 or 1");
}

bool statisticsFrom(bool requested) {
  return switchFrom(requested, "PKM_DDS_STATISTICS");
}

// Fast DDS statistics (what Fast DDS Monitor shows): the participant property
// "fastdds.statistics" names the statistics DataWriters to create, ';'-separated. All of them:
// latencies, throughput, sent / lost / resent data, protocol counters, discovery.
constexpr const char* kStatisticsTopics[] = {
    eprosima::fastdds::statistics::HISTORY_LATENCY_TOPIC,
    eprosima::fastdds::statistics::NETWORK_LATENCY_TOPIC,
    eprosima::fastdds::statistics::PUBLICATION_THROUGHPUT_TOPIC,
    eprosima::fastdds::statistics::SUBSCRIPTION_THROUGHPUT_TOPIC,
    eprosima::fastdds::statistics::RTPS_SENT_TOPIC,
    eprosima::fastdds::statistics::RTPS_LOST_TOPIC,
    eprosima::fastdds::statistics::RESENT_DATAS_TOPIC,
    eprosima::fastdds::statistics::HEARTBEAT_COUNT_TOPIC,
    eprosima::fastdds::statistics::ACKNACK_COUNT_TOPIC,
    eprosima::fastdds::statistics::NACKFRAG_COUNT_TOPIC,
    eprosima::fastdds::statistics::GAP_COUNT_TOPIC,
    eprosima::fastdds::statistics::DATA_COUNT_TOPIC,
    eprosima::fastdds::statistics::PDP_PACKETS_TOPIC,
    eprosima::fastdds::statistics::EDP_PACKETS_TOPIC,
    eprosima::fastdds::statistics::DISCOVERY_TOPIC,
    eprosima::fastdds::statistics::SAMPLE_DATAS_TOPIC,
    eprosima::fastdds::statistics::PHYSICAL_DATA_TOPIC};

void enableStatistics(DomainParticipantQos& qos) {
  std::string topics;
  for (const char* t : kStatisticsTopics) topics += (topics.empty() ? "" : ";") + std::string(t);
  qos.properties().properties().emplace_back("fastdds.statistics", topics);
}

// Fast DDS 2.9's DomainParticipant::delete_contained_entities() deletes the statistics
// DataWriters with the rest of the builtin publisher but leaves them in the participant's
// statistics listener: the endpoint removals it announces next count an EDP packet, and the
// listener writes that count to the freed EDP-packets DataWriter (a use after free: SIGSEGV
// in DataWriterImpl::write under StatisticsParticipantImpl::on_edp_packet, a std::system_error
// "Invalid argument" from a freed mutex, or a hang on one). disable_statistics_datawriter()
// unhooks each writer from the listener before deleting it (what Fast DDS itself does since
// eProsima/Fast-DDS#4891). Also covers writers that Fast DDS's FASTDDS_STATISTICS variable
// created. A participant without statistics writers: each call finds nothing and returns.
// narrow() is Fast DDS's own way to the statistics API: it hands back the participant the
// factory made (a dds::DomainParticipant) as a statistics::dds::DomainParticipant, a derived
// class without members of its own. UBSan's vptr check (the sanitizer pass of test.sh) calls
// the member call on it undefined; that check is off for this one function.
__attribute__((no_sanitize("vptr"))) void disableStatistics(
    eprosima::fastdds::dds::DomainParticipant* participant) {
  auto* stats = eprosima::fastdds::statistics::dds::DomainParticipant::narrow(participant);
  if (stats == nullptr) return;
  for (const char* t : kStatisticsTopics) stats->disable_statistics_datawriter(t);
}
}  // namespace

std::string ros2TopicName(const std::string& topic) {
  return "rt/" + topic;
}

std::string ros2TypeName(const std::string& type) {
  // "pkm::msg::X" -> "pkm::msg::dds_::X_": the namespace ROS 2's type support adds.
  const std::size_t last = type.rfind("::");
  if (last == std::string::npos) return type + "_";
  return type.substr(0, last) + "::dds_::" + type.substr(last + 2) + "_";
}

bool ros2NamesFrom(bool requested) {
  return switchFrom(requested, "PKM_ROS2_NAMES");
}

Participant::Participant(const ParticipantOptions& options)
    : profiles_file_(options.profiles_file.empty() ? defaultProfilesFile() : options.profiles_file),
      domain_(domainFrom(options.domain)),
      ros2_names_(ros2NamesFrom(options.ros2_names)) {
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
  const std::string profile = participantProfile(options);
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_file_ + ": no participant profile '" + profile + "'");
  }
  if (!options.name.empty()) qos.name(options.name);
  if (statisticsFrom(options.statistics)) enableStatistics(qos);
  servers_ = applyDiscovery(qos, options);
  const std::string multicast_warning = securedMulticastWarning(qos, options);
  const SecuritySetting security = resolveSecurity(options);
  security_identity_ = applySecurity(qos, options);
  if (!security_identity_.empty()) {
    permissions_file_ = securityFiles(security.dir, security.identity).permissions;
    security_dir_ = security.dir;
  }
  registerTypes();  // before discovery threads exist (see topics.cpp)
  watch_ = std::make_unique<DiscoveryWatch>();
  participant_ = factory->create_participant(static_cast<DomainId_t>(domain_), qos, watch_.get(),
                                             StatusMask::none());
  if (participant_ == nullptr) {
    throw DdsError("cannot create the DDS participant" +
                   (security_identity_.empty()
                        ? std::string()
                        : " with DDS Security identity '" + security_identity_ + "' of " +
                              security.dir + " (Fast DDS's security log above says why)"));
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw DdsError("cannot create the DDS publisher / subscriber");
  }
  if (options.on_created) {
    options.on_created(securityNotice(options) +
                       (multicast_warning.empty() ? "" : "; " + multicast_warning));
  }
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    disableStatistics(participant_);  // first: see disableStatistics
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

std::vector<std::string> Participant::unansweredDiscoveryServers() const {
  std::vector<std::string> out;
  std::lock_guard lock(watch_->mutex);
  for (std::size_t i = 0; i < servers_.prefixes.size(); ++i) {
    if (!watch_->present.contains(servers_.prefixes[i])) out.push_back(servers_.descriptions[i]);
  }
  return out;
}

bool Participant::mayPublish(const std::string& name) const {
  if (security_identity_.empty()) return true;
  return dds::mayPublish(securityFiles(security_dir_, security_identity_), wireTopicName(name));
}

std::string Participant::wireTopicName(const std::string& topic) const {
  return ros2_names_ ? ros2TopicName(topic) : topic;
}

Topic* Participant::topic(const std::string& name, const TypeSupport& type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).empty()) {
    TypeSupport t = type;
    if (t.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register DDS type " + type.get_type_name());
    }
  }
  const std::string wire = wireTopicName(name);
  Topic* topic = participant_->create_topic(wire, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw DdsError("cannot create DDS topic " + wire +
                   (security_identity_.empty()
                        ? std::string()
                        : ": DDS Security identity '" + security_identity_ +
                              "' has no grant for it (" + permissions_file_ + ")"));
  }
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
