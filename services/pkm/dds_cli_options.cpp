#include "dds_cli_options.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "dds_fastdds_workaround.hpp"
#include "pkm/dds/security.hpp"
#include "service_main.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

void declareDdsOptions(CLI::App& c) {
  const std::string group = "DDS options (as for every service, services/README.md)";
  cmdline::value(c, "domain", "N", "DDS domain id 0..232")
      ->envname("PKM_DDS_DOMAIN")
      ->default_str("0")
      ->check(cmdline::integerIn(0, 232, "a DDS domain id 0..232"))
      ->group(group);
  cmdline::value(c, "dds-profiles", "FILE", "Fast DDS XML profiles")
      ->envname("PKM_DDS_PROFILES")
      ->default_str("the source tree's deploy/dds/pkm-profiles.xml")
      ->group(group);
  cmdline::value(c, "discovery-server", "IP:PORT[;IP:PORT]",
                 "Fast DDS Discovery Server(s) instead of multicast")
      ->envname("PKM_DISCOVERY_SERVER")
      ->default_str("$ROS_DISCOVERY_SERVER")
      ->check(svc::discoveryServerList())
      ->group(group);
  cmdline::value(c, "security", "DIR",
                 "DDS Security from a deploy/security/make-pki.sh directory; none: unsecured")
      ->envname("PKM_SECURITY")
      ->group(group);
  cmdline::value(c, "identity", "NAME", "the DDS Security identity in it")
      ->envname("PKM_IDENTITY")
      ->default_str("operator")
      ->group(group);
  cmdline::flag(c, "ros2-names",
                "ROS 2 names: topics rt/pkm/..., types pkm::msg::dds_::X_, as the stack's (also "
                "$PKM_ROS2_NAMES=1)")
      ->group(group);
  cmdline::flag(c, "dds-statistics", "Fast DDS statistics writers (also $PKM_DDS_STATISTICS=1)")
      ->group(group);
}

void declareStackConfig(CLI::App& c, const std::string& what) {
  cmdline::value(c, "config", "FILE", "mechanism YAML " + what)
      ->envname("PKM_CONFIG")
      ->default_str("the source tree's deploy/config/hkust-rig.yaml");
}

bool ddsRos2Names(const Args& args) {
  try {
    return dds::ros2NamesFrom(args.has("ros2-names"));
  } catch (const dds::DdsError& e) {
    throw UsageError(e.what());
  }
}

int ddsDomain(const Args& args) {
  // --domain or $PKM_DDS_DOMAIN, checked 0..232 by its validator.
  return args.has("domain") ? std::stoi(args.get("domain")) : 0;
}

std::string ddsProfiles(const Args& args) {
  const std::string file =
      args.has("dds-profiles") ? args.get("dds-profiles") : dds::defaultProfilesFile();
  std::error_code ec;
  const auto abs = std::filesystem::absolute(file, ec);
  return ec ? file : abs.string();
}

std::string ddsDiscoveryServers(const Args& args) {
  // --discovery-server or $PKM_DISCOVERY_SERVER (checked by its validator), else
  // $ROS_DISCOVERY_SERVER.
  if (args.has("discovery-server")) return args.get("discovery-server");
  std::string source;
  const std::string text = dds::defaultDiscoveryServers(&source);
  if (!text.empty()) {
    try {
      dds::parseDiscoveryServers(text, source);
    } catch (const dds::DdsError& e) {
      throw UsageError(e.what());
    }
  }
  return text;
}

dds::ParticipantOptions participantOptions(const Args& args, const std::string& name) {
  prebuildDdsTypes();  // before the process's first participant
  dds::ParticipantOptions o;
  o.profiles_file = ddsProfiles(args);
  o.domain = ddsDomain(args);
  o.name = name;
  o.discovery_servers = ddsDiscoveryServers(args);
  if (args.has("discovery-server")) o.discovery_source = args.source("discovery-server");
  o.discovery_role = dds::DiscoveryRole::kSuperClient;
  o.security_dir = ddsSecurity(args);
  o.identity = args.get("identity", "");
  o.default_identity = "operator";
  // Unsecured: said once per process, on stderr (stdout is the command's output), when stderr
  // is a terminal: a script's error stays the one line it reads. Secured, a bad file is the
  // one line of a failure, so nothing is said before it.
  static bool told = false;
  if (!told && dds::resolveSecurity(o).dir.empty() && isatty(STDERR_FILENO) == 1) {
    told = true;
    std::cerr << "pkm: " << dds::securityNotice(o) << std::endl;
  }
  o.ros2_names = ddsRos2Names(args);
  o.statistics = args.has("dds-statistics");  // else $PKM_DDS_STATISTICS (the DDS layer)
  return o;
}

std::string ddsSecurity(const Args& args) {
  const std::string dir = args.has("security") ? args.get("security") : dds::defaultSecurityDir();
  if (dir.empty()) return "";
  std::error_code ec;
  const auto abs = std::filesystem::absolute(dir, ec);
  return ec ? dir : abs.string();
}

std::string configFile(const Args& args) {
  const std::string file = args.get("config", PKM_DEFAULT_CONFIG);  // or $PKM_CONFIG
  std::error_code ec;
  const auto abs = std::filesystem::absolute(file, ec);
  return ec ? file : abs.string();
}

std::chrono::milliseconds secondsOption(const Args& args, const std::string& key, double fallback) {
  const double s = args.number(key, fallback);
  if (!(s > 0.0) || s > 1e6) throw UsageError("--" + key + " must be a positive number of seconds");
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0 + 0.5));
}

}  // namespace pkm::cli
