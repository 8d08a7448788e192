#pragma once
// A DDS participant created from a named profile of a Fast DDS XML file (deploy/dds/).
// QoS lives in the XML, code names profiles. Only libs/dds includes Fast DDS headers.

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class TypeSupport;
}  // namespace eprosima::fastdds::dds

namespace pkm::dds {

/// A start-up error of the DDS layer (bad XML, missing profile, ...): one clear line.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How a participant takes part in Discovery Server discovery (when a server list is in force).
enum class DiscoveryRole {
  kClient,       ///< services: learn only the endpoints that match their own
  kSuperClient,  ///< monitoring tools (the CLI, pkm launch's observer): learn every endpoint
};

/// One entry of a Discovery Server list: server id `id` (its position in the list) at ip:port.
struct DiscoveryServerAddress {
  int id = 0;
  std::string ip;  ///< IPv4 literal
  int port = 11811;
};

/// Parses "IP[:PORT][;IP[:PORT]...]" (the format of Fast DDS's ROS_DISCOVERY_SERVER: server id
/// = position, an empty position skips an id, the port defaults to 11811). `what` names the
/// option or variable in the error. Throws DdsError with one line on a malformed list.
std::vector<DiscoveryServerAddress> parseDiscoveryServers(const std::string& text,
                                                          const std::string& what);

/// The Discovery Server list in force when ParticipantOptions::discovery_servers is empty:
/// $PKM_DISCOVERY_SERVER, else $ROS_DISCOVERY_SERVER, else "" (the profile's own discovery).
/// *source receives the variable's name (or "").
std::string defaultDiscoveryServers(std::string* source = nullptr);

/// Parses "IP[;IP...]" (IPv4 addresses, ';'-separated, empty entries skipped). `what` names the
/// option or variable in the error. Throws DdsError with one line on a malformed list.
std::vector<std::string> parsePeers(const std::string& text, const std::string& what);

/// $PKM_DDS_PEERS, else "".
std::string defaultPeers();

/// ROS 2 names (what rmw_fastrtps and rmw_cyclonedds put on the wire for a ROS 2 topic and
/// message type): "pkm/ee_state" -> "rt/pkm/ee_state" (ROS 2 topic /pkm/ee_state), and
/// "pkm::msg::EndEffectorState" -> "pkm::msg::dds_::EndEffectorState_" (ROS 2 type
/// pkm/msg/EndEffectorState of the interface package idl/ros2/pkm). Same CDR either way.
std::string ros2TopicName(const std::string& topic);
std::string ros2TypeName(const std::string& type);

/// Whether ROS 2 names are in force: `requested`, else $PKM_ROS2_NAMES (1 on, 0 or unset off).
/// Throws DdsError naming the variable when it is anything else.
bool ros2NamesFrom(bool requested);

struct ParticipantOptions {
  std::string profiles_file;  ///< Fast DDS XML profiles
  /// The participant profile (transports, discovery) in the profiles file. Empty:
  /// $PKM_DDS_PARTICIPANT, else "pkm_participant" ("pkm_participant_secured" with DDS
  /// Security on; participantProfile()).
  std::string participant_profile;
  int domain = -1;   ///< -1: $PKM_DDS_DOMAIN, else 0
  std::string name;  ///< participant name (shown by tools)
  /// Fast DDS statistics DataWriters (_fastdds_statistics_* topics, for Fast DDS Monitor).
  /// false: on only if $PKM_DDS_STATISTICS is 1.
  bool statistics = false;
  /// ROS 2 names for every topic and type of this participant (ros2TopicName, ros2TypeName).
  /// false: on only if $PKM_ROS2_NAMES is 1.
  bool ros2_names = false;
  /// Discovery Server list "IP:PORT[;IP:PORT]" (parseDiscoveryServers). Empty:
  /// defaultDiscoveryServers(); none at all: the profile's discovery (multicast by default).
  /// With a list the participant is a Discovery Server CLIENT / SUPER_CLIENT of every server
  /// in it (GUID prefix of server id i as `fastdds discovery -i i` makes it).
  std::string discovery_servers;
  /// Where discovery_servers came from, as messages name it ("" : "--discovery-server"; a
  /// command line that took it from $PKM_DISCOVERY_SERVER says "PKM_DISCOVERY_SERVER").
  std::string discovery_source;
  DiscoveryRole discovery_role = DiscoveryRole::kClient;
  /// Unicast initial peers "IP[;IP...]" (parsePeers): the hosts whose participants this one
  /// announces itself to, besides the profile's own initial peers (every participant id 0..31 of
  /// each). What a site without multicast needs, and with DDS Security the only way across hosts
  /// on Fast DDS 2.9.1. Empty: $PKM_DDS_PEERS (how services, `pkm launch`, the command line and
  /// the benches take it); none at all: the profile's.
  std::string peers;
  /// DDS Security (security.hpp): a directory made by deploy/security/make-pki.sh. Empty:
  /// $PKM_SECURITY; none at all: an unsecured participant, as without security.
  std::string security_dir;
  /// The identity of that directory to take part as. Empty: $PKM_IDENTITY, else
  /// default_identity (a service: its role, e.g. "gateway"; the command line: "operator").
  std::string identity;
  std::string default_identity = "operator";
  /// Called once the participant exists, with securityNotice(): a process says whether it
  /// is secured after its start-up succeeded, so that a start-up error stays its one line.
  std::function<void(const std::string&)> on_created;
};

/// The security directory and identity in force for `options` (dir empty: security off).
struct SecuritySetting {
  std::string dir;
  std::string identity;
};
SecuritySetting resolveSecurity(const ParticipantOptions& options);

/// The one start-up line about security: "DDS Security on: identity 'gateway' from DIR" or
/// "DDS Security off: unsecured participant (no --security DIR, no $PKM_SECURITY)".
std::string securityNotice(const ParticipantOptions& options);

/// The Discovery Servers a participant was given: their descriptions and GUID prefixes.
struct DiscoveryServerSetup {
  std::vector<std::string> descriptions;  ///< "server 0 at 169.254.1.2:11811"
  std::vector<std::string> prefixes;      ///< their GUID prefixes, as Fast DDS prints them
  std::string source;  ///< where the list came from: --discovery-server or the variable's name
};

/// The default profiles file: $PKM_DDS_PROFILES, else deploy/dds/pkm-profiles.xml of the
/// source tree this binary was built from.
std::string defaultProfilesFile();

/// The default participant profile: $PKM_DDS_PARTICIPANT, else "pkm_participant".
std::string defaultParticipantProfile();

/// The participant profile in force for `options`: options.participant_profile, else
/// $PKM_DDS_PARTICIPANT, else "pkm_participant_secured" when DDS Security is on
/// (resolveSecurity) and "pkm_participant" when it is off. The secured profile discovers over
/// unicast only: Fast DDS 2.9.1 can leave a pair of participants unauthenticated for good when
/// two receive threads discover participants at once (deploy/dds/pkm-profiles.xml says why).
std::string participantProfile(const ParticipantOptions& options);

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const std::string& profilesFile() const { return profiles_file_; }
  int domain() const { return domain_; }
  /// ROS 2 names in force (ParticipantOptions::ros2_names).
  bool ros2Names() const { return ros2_names_; }
  /// The DDS topic name of a pkm topic on this participant: itself, or its ROS 2 name.
  std::string wireTopicName(const std::string& topic) const;
  /// The Discovery Servers in force, e.g. "server 0 at 169.254.1.2:11811"; empty without.
  const std::vector<std::string>& discoveryServers() const { return servers_.descriptions; }
  /// The DDS Security identity and permissions file in force ("" when unsecured).
  const std::string& securityIdentity() const { return security_identity_; }
  const std::string& permissionsFile() const { return permissions_file_; }
  /// Whether this participant may publish the pkm topic `name` (under wireTopicName(name)):
  /// always unsecured; secured, what its grant allows (mayPublish in security.hpp).
  bool mayPublish(const std::string& name) const;
  /// The Discovery Servers from which no announcement has arrived yet (or whose lease
  /// lapsed), described as discoveryServers() does.
  std::vector<std::string> unansweredDiscoveryServers() const;

  /// The topic of that pkm name (created under wireTopicName(name), and its type registered,
  /// on first use); `type` must carry the wire type name (makeTypeSupport(name, ros2Names())).
  eprosima::fastdds::dds::Topic* topic(const std::string& name,
                                       const eprosima::fastdds::dds::TypeSupport& type);

  /// Throws DdsError naming the file if the XML has no writer / reader profile of that name.
  void requireWriterProfile(const std::string& profile) const;
  void requireReaderProfile(const std::string& profile) const;

 private:
  struct DiscoveryWatch;
  std::string profiles_file_;
  int domain_ = 0;
  bool ros2_names_ = false;
  DiscoveryServerSetup servers_;
  std::string security_identity_;
  std::string permissions_file_;
  std::string security_dir_;
  std::unique_ptr<DiscoveryWatch> watch_;  ///< outlives participant_ (declared before it)
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace pkm::dds
