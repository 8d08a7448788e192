#pragma once
// The options every DDS subcommand shares with the services (services/README.md):
// --domain N, --dds-profiles FILE, --lockstep, and the default mechanism config.

#include <chrono>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_args.hpp"
#include "pkm/dds/participant.hpp"

namespace pkm::cli {

/// The options every DDS subcommand shares with the services, in their own help group: --domain
/// N, --dds-profiles FILE, --discovery-server LIST, --security DIR, --identity NAME (each with
/// its environment variable), --ros2-names, --dds-statistics.
void declareDdsOptions(CLI::App& c);

/// --config FILE for what the command needs of the mechanism (`what`), default $PKM_CONFIG,
/// else the source tree's deploy/config/hkust-rig.yaml.
void declareStackConfig(CLI::App& c, const std::string& what);

/// --ros2-names, else $PKM_ROS2_NAMES (1 on, 0 off; anything else is a UsageError).
bool ddsRos2Names(const Args& args);

/// --domain N (0..232; UsageError otherwise), else $PKM_DDS_DOMAIN, else 0.
int ddsDomain(const Args& args);

/// --dds-profiles FILE, else $PKM_DDS_PROFILES, else deploy/dds/pkm-profiles.xml of the
/// source tree (made absolute, so that children started elsewhere find it too).
std::string ddsProfiles(const Args& args);

/// --discovery-server LIST, else $PKM_DISCOVERY_SERVER, else $ROS_DISCOVERY_SERVER, else ""
/// (multicast discovery); a malformed list is a UsageError naming the option or variable.
std::string ddsDiscoveryServers(const Args& args);

/// --security DIR, else $PKM_SECURITY, else "" (unsecured), made absolute.
std::string ddsSecurity(const Args& args);

/// The participant options of a command (ROS 2 names with ddsRos2Names; a Discovery Server
/// SUPER_CLIENT when a server list is in force: the command line watches every endpoint; DDS
/// Security from --security / --identity, default identity "operator"; says once on stderr
/// whether security is on) (and the Fast DDS workaround of dds_fastdds_workaround.hpp, so call
/// it before creating the participant).
dds::ParticipantOptions participantOptions(const Args& args, const std::string& name);

/// --config FILE, else $PKM_CONFIG, else deploy/config/hkust-rig.yaml of the source tree.
std::string configFile(const Args& args);

/// A positive number of seconds from --key (UsageError when not positive).
std::chrono::milliseconds secondsOption(const Args& args, const std::string& key, double fallback);

}  // namespace pkm::cli
