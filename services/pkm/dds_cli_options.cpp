#include "dds_cli_options.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "dds_fastdds_workaround.hpp"
#include "pkm/dds/security.hpp"

namespace pkm::cli {

std::set<std::string> ddsValueOptions(std::set<std::string> more) {
  more.insert("domain");
  more.insert("dds-profiles");
  more.insert("discovery-server");
  more.insert("security");
  more.insert("identity");
  return more;
}

std::set<std::string> ddsFlags(std::set<std::string> more) {
  more.insert("ros2-names");
  more.insert("dds-statistics");
  return more;
}

bool ddsRos2Names(const Args& args) {
  try {
    return dds::ros2NamesFrom(args.has("ros2-names"));
  } catch (const dds::DdsError& e) {
    throw UsageError(e.what());
  }
}

int ddsDomain(const Args& args) {
  std::string text;
  if (args.has("domain")) {
    text = args.get("domain");
  } else if (const char* env = std::getenv("PKM_DDS_DOMAIN"); env != nullptr && *env != '\0') {
    text = env;
  } else {
    return 0;
  }
  char* end = nullptr;
  const long d = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || d < 0 || d > 232) {
    throw UsageError("--domain: '" + text + "' is not a DDS domain id 0..232");
  }
  return static_cast<int>(d);
}

std::string ddsProfiles(const Args& args) {
  const std::string file =
      args.has("dds-profiles") ? args.get("dds-profiles") : dds::defaultProfilesFile();
  std::error_code ec;
  const auto abs = std::filesystem::absolute(file, ec);
  return ec ? file : abs.string();
}

std::string ddsDiscoveryServers(const Args& args) {
  std::string source = "--discovery-server";
  const std::string text = args.has("discovery-server") ? args.get("discovery-server")
                                                        : dds::defaultDiscoveryServers(&source);
  if (args.has("discovery-server") || !text.empty()) {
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
  std::string file;
  if (args.has("config")) {
    file = args.get("config");
  } else if (const char* env = std::getenv("PKM_CONFIG"); env != nullptr && *env != '\0') {
    file = env;
  } else {
    file = PKM_DEFAULT_CONFIG;
  }
  std::error_code ec;
  const auto abs = std::filesystem::absolute(file, ec);
  return ec ? file : abs.string();
}

std::chrono::milliseconds secondsOption(const Args& args, const std::string& key, double fallback) {
  const double s = args.number(key, fallback);
  if (!(s > 0.0) || s > 1e6) throw UsageError("--" + key + " must be a positive number of seconds");
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0 + 0.5));
}

std::vector<std::string> takePositionals(std::vector<std::string>& argv,
                                         const std::set<std::string>& value_options) {
  std::vector<std::string> words;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.rfind("--", 0) != 0) {
      words.push_back(a);
      continue;
    }
    rest.push_back(a);
    if (a.find('=') == std::string::npos && value_options.contains(a.substr(2)) &&
        i + 1 < argv.size()) {
      rest.push_back(argv[++i]);
    }
  }
  argv = rest;
  return words;
}

}  // namespace pkm::cli
