#pragma once
// A DDS participant created from a named profile of a Fast DDS XML file (deploy/dds/).
// QoS lives in the XML, code names profiles. Only libs/dds includes Fast DDS headers.

#include <map>
#include <memory>
#include <stdexcept>
#include <string>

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

struct ParticipantOptions {
  std::string profiles_file;  ///< Fast DDS XML profiles
  /// The participant profile (transports, discovery) in the profiles file. Empty:
  /// $PKM_DDS_PARTICIPANT, else "pkm_participant".
  std::string participant_profile;
  int domain = -1;   ///< -1: $PKM_DDS_DOMAIN, else 0
  std::string name;  ///< participant name (shown by tools)
  /// Fast DDS statistics DataWriters (_fastdds_statistics_* topics, for Fast DDS Monitor).
  /// false: on only if $PKM_DDS_STATISTICS is 1.
  bool statistics = false;
};

/// The default profiles file: $PKM_DDS_PROFILES, else deploy/dds/pkm-profiles.xml of the
/// source tree this binary was built from.
std::string defaultProfilesFile();

/// The default participant profile: $PKM_DDS_PARTICIPANT, else "pkm_participant".
std::string defaultParticipantProfile();

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const std::string& profilesFile() const { return profiles_file_; }
  int domain() const { return domain_; }

  /// The topic of that name, created (and its type registered) on first use.
  eprosima::fastdds::dds::Topic* topic(const std::string& name,
                                       const eprosima::fastdds::dds::TypeSupport& type);

  /// Throws DdsError naming the file if the XML has no writer / reader profile of that name.
  void requireWriterProfile(const std::string& profile) const;
  void requireReaderProfile(const std::string& profile) const;

 private:
  std::string profiles_file_;
  int domain_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace pkm::dds
