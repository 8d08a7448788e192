#pragma once
// Inside libs/dds: the QoS of a raw Fast DDS participant (Participant's and discover()'s) from
// the pkm options.

#include <string>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "pkm/dds/participant.hpp"

namespace pkm::dds {

/// Applies the Discovery Server list of `options` (or the default one) to qos: for code that
/// creates a raw Fast DDS participant. Returns the servers' descriptions and GUID prefixes
/// (empty without a list). Throws DdsError on a malformed list.
DiscoveryServerSetup applyDiscoveryServers(eprosima::fastdds::dds::DomainParticipantQos& qos,
                                           const ParticipantOptions& options);

/// Applies the DDS Security setting of `options` (resolveSecurity) to qos, after checking its
/// files (checkSecurityFiles: throws DdsError with one line). For code that creates a raw
/// Fast DDS participant. Returns the identity in force ("" : unsecured).
std::string applySecurity(eprosima::fastdds::dds::DomainParticipantQos& qos,
                          const ParticipantOptions& options);

}  // namespace pkm::dds
