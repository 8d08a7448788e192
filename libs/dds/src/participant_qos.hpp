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

/// Applies the discovery of `options` to qos: the unicast initial peers (parsePeers; the
/// option, else $PKM_DDS_PEERS) and the Discovery Server list (applyDiscoveryServers). With
/// DDS Security on (resolveSecurity) a Discovery Server list is refused (DdsError, one line):
/// Fast DDS 2.9.1 has no secure Discovery Server, and secured clients of one discover nothing
/// (tests/security/test_secured_discovery.cpp shows both ways it fails). Throws DdsError on a
/// malformed list.
DiscoveryServerSetup applyDiscovery(eprosima::fastdds::dds::DomainParticipantQos& qos,
                                    const ParticipantOptions& options);

/// "" or the one-line warning for a secured participant whose discovery goes over multicast
/// (the profile's metatraffic multicast, or Fast DDS's default one): Fast DDS 2.9.1 can leave a
/// pair of such participants unauthenticated for good (deploy/dds/pkm-profiles.xml says why).
std::string securedMulticastWarning(const eprosima::fastdds::dds::DomainParticipantQos& qos,
                                    const ParticipantOptions& options);

/// Applies the DDS Security setting of `options` (resolveSecurity) to qos, after checking its
/// files (checkSecurityFiles: throws DdsError with one line). For code that creates a raw
/// Fast DDS participant. Returns the identity in force ("" : unsecured).
std::string applySecurity(eprosima::fastdds::dds::DomainParticipantQos& qos,
                          const ParticipantOptions& options);

}  // namespace pkm::dds
