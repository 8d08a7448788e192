#pragma once
// What is out there on a DDS domain: participants and their writers / readers, as seen by a
// listening participant through the builtin discovery (SPDP / SEDP) for a while (`pkm topics
// --live`).

#include <chrono>
#include <string>
#include <vector>

#include "pkm/dds/participant.hpp"

namespace pkm::dds {

struct DiscoveredParticipant {
  std::string name;
  std::string guid_prefix;
};

struct DiscoveredEndpoint {
  std::string kind;  ///< "writer" or "reader"
  std::string topic;
  std::string type;
  std::string participant;  ///< name of its participant ("" if not discovered)
  std::string reliability;  ///< "reliable" / "best-effort"
  std::string durability;   ///< "volatile" / "transient-local" / ...
};

struct DiscoverySnapshot {
  std::vector<DiscoveredParticipant> participants;  ///< sorted by name
  std::vector<DiscoveredEndpoint> endpoints;        ///< sorted by topic, kind, participant
};

/// Listens on the domain for `duration` with a participant made from the profiles file's
/// participant profile (and options' Discovery Servers) and returns what it discovered (not
/// itself). Throws DdsError.
DiscoverySnapshot discover(const dds::ParticipantOptions& options,
                           std::chrono::milliseconds duration);

}  // namespace pkm::dds
