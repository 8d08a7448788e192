#include "service_main.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "pkm/model/config_loader.hpp"

namespace pkm::svc {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) {
  g_stop.store(true);
}
}  // namespace

const std::atomic<bool>& stopFlag() {
  return g_stop;
}

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

namespace {

// An integer option in [lo, hi] as CLI11 checks it; otherwise "--opt: 'v' is not <what>".
CLI::Validator integerIn(long long lo, long long hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& v) -> std::string {
        char* end = nullptr;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || n < lo || n > hi) return "'" + v + "' is not " + what;
        return "";
      },
      "");
}

}  // namespace

ServiceArgs parseServiceArgs(int argc, char** argv, const std::set<std::string>& extra_values) {
  ServiceArgs a;
  // One CLI11 parser for every service (help is runService's, so no help flag here). Its
  // errors are re-worded to the services' one-line forms (services/README.md, test_usage).
  CLI::App app;
  app.set_help_flag();
  app.allow_extras();
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // the last wins
  app.add_option("--config", a.config);
  app.add_option("--dds-profiles", a.dds_profiles);
  app.add_option("--dds-participant", a.dds_participant);
  app.add_option("--domain", a.domain)->check(integerIn(0, 232, "a domain id 0..232"));
  app.add_option("--discovery-server", a.discovery_servers);
  app.add_option("--security", a.security);
  app.add_option("--identity", a.identity);
  app.add_flag("--lockstep", a.lockstep);
  app.add_flag("--dds-statistics", a.dds_statistics);
  app.add_flag("--ros2-names", a.ros2_names);
  app.add_option("--cycles", a.cycles)
      ->check(integerIn(0, std::numeric_limits<long long>::max(), "a non-negative integer"));
  app.add_option("--rt-priority", a.rt_priority)->check(integerIn(0, 99, "a priority 0..99"));
  std::map<std::string, std::string> extra;
  std::map<std::string, CLI::Option*> extra_options;
  for (const std::string& name : extra_values) {
    extra_options[name] = app.add_option("--" + name, extra[name]);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ArgumentMismatch& e) {
    // "--domain: 1 required INT missing": the option given last without its value.
    const std::string what = e.what();
    throw std::runtime_error("option " + what.substr(0, what.find(':')) + " needs a value");
  } catch (const CLI::ParseError& e) {
    throw std::runtime_error(e.what());  // "--domain: '999' is not a domain id 0..232"
  }
  if (!app.remaining().empty()) {
    throw std::runtime_error("unknown argument '" + app.remaining().front() + "'");
  }
  for (const auto& [name, option] : extra_options) {
    if (option->count() > 0) a.extra[name] = extra[name];
  }
  if (!a.discovery_servers.empty()) {
    dds::parseDiscoveryServers(a.discovery_servers, "--discovery-server");  // throws if malformed
  }
  if (a.config.empty()) throw std::runtime_error("missing required option --config FILE");
  return a;
}

std::string cyclicProfile(const std::string& topic, const std::string& role, bool lockstep) {
  return topic + (lockstep ? "_lockstep_" : "_") + role;
}

dds::ParticipantOptions participantOptions(const ServiceArgs& args, const std::string& name) {
  dds::ParticipantOptions o;
  o.profiles_file = args.dds_profiles;
  o.participant_profile = args.dds_participant;
  o.domain = args.domain;
  o.name = name;
  o.statistics = args.dds_statistics;
  o.ros2_names = args.ros2_names;
  o.discovery_servers = args.discovery_servers;
  o.discovery_role = dds::DiscoveryRole::kClient;
  o.security_dir = args.security;
  o.identity = args.identity;
  o.default_identity = serviceIdentity(name);
  o.on_created = [name](const std::string& notice) {
    static bool told = false;  // once per process, once its participant exists
    if (!told) {
      told = true;
      spdlog::info("{}: {}", name, notice);
    }
  };
  return o;
}

std::string serviceIdentity(const std::string& name) {
  std::string role = name.rfind("pkm-", 0) == 0 ? name.substr(4) : name;
  const std::string gateway = "gateway";
  if (role.size() >= gateway.size() &&
      role.compare(role.size() - gateway.size(), gateway.size(), gateway) == 0) {
    role = gateway;
  }
  return role;
}

RealtimeResult applyRealtime(int priority) {
  RealtimeResult r;
  if (priority <= 0) return r;
  r.requested = true;
  // Lock first: page faults in the cycle are the commonest latency source after scheduling.
  r.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const int lock_errno = r.memory_locked ? 0 : errno;
  sched_param sp{};
  sp.sched_priority = std::min(priority, sched_get_priority_max(SCHED_FIFO));
  r.granted = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  const int sched_errno = r.granted ? 0 : errno;
  if (r.granted) {
    r.message = "real-time: SCHED_FIFO priority " + std::to_string(sp.sched_priority);
  } else {
    r.message = "real-time: SCHED_FIFO priority " + std::to_string(sp.sched_priority) +
                " refused (" + std::strerror(sched_errno) + "); running with normal scheduling";
  }
  r.message += r.memory_locked
                   ? ", memory locked"
                   : std::string(", memory not locked (") + std::strerror(lock_errno) + ")";
  return r;
}

std::string serviceUsage(const char* name, const ServiceHelp& help) {
  std::string s = std::string("usage: ") + name + " " +
                  (*help.usage != '\0' ? help.usage : "--config FILE [options]") + "\n";
  if (*help.summary != '\0') s += std::string(help.summary) + "\n";
  s += "\noptions (services/README.md):\n"
       "  --config FILE          mechanism YAML (deploy/config/hkust-rig.yaml) with the nodes'\n"
       "                         optional sections (required)\n"
       "  --dds-profiles FILE    Fast DDS XML profiles (default $PKM_DDS_PROFILES, else\n"
       "                         deploy/dds/pkm-profiles.xml)\n"
       "  --dds-participant P    participant profile (default $PKM_DDS_PARTICIPANT, else\n"
       "                         pkm_participant)\n"
       "  --domain N             DDS domain id 0..232 (default $PKM_DDS_DOMAIN, else 0)\n"
       "  --security DIR         DDS Security from a deploy/security/make-pki.sh directory\n"
       "                         (default $PKM_SECURITY; none: unsecured, said at start-up)\n"
       "  --identity NAME        the identity in it (default $PKM_IDENTITY, else the role)\n"
       "  --discovery-server IP:PORT[;IP:PORT]  Fast DDS Discovery Server(s) instead of\n"
       "                         multicast (default $PKM_DISCOVERY_SERVER, else\n"
       "                         $ROS_DISCOVERY_SERVER)\n"
       "  --dds-statistics       Fast DDS statistics writers (also $PKM_DDS_STATISTICS=1)\n"
       "  --ros2-names           ROS 2 names: topics rt/pkm/..., types pkm::msg::dds_::X_\n"
       "                         (also $PKM_ROS2_NAMES=1)\n"
       "  --lockstep             lock-step simulation profiles for the cyclic topics\n"
       "  --cycles N             (sim gateway) stop after N cycles (0: until signalled)\n"
       "  --rt-priority N        SCHED_FIFO priority 1..99 with memory locked (0: normal)\n";
  s += help.options;
  s += "  -h, --help             this help\n";
  return s;
}

int runService(const char* name, int argc, char** argv, const std::set<std::string>& extra_values,
               const std::function<int(const ServiceArgs&)>& body) {
  return runService(name, ServiceHelp{}, argc, argv, extra_values, body);
}

int runService(const char* name, const ServiceHelp& help, int argc, char** argv,
               const std::set<std::string>& extra_values,
               const std::function<int(const ServiceArgs&)>& body) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << serviceUsage(name, help);
      return 0;
    }
  }
  spdlog::set_pattern("%H:%M:%S.%e %l %v");
  ServiceArgs args;
  try {
    args = parseServiceArgs(argc, argv, extra_values);  // throws only for usage errors
  } catch (const std::runtime_error& e) {
    std::cerr << name << ": " << e.what() << " (see " << name << " --help)" << std::endl;
    return 2;
  }
  try {
    installSignalHandlers();
    const RealtimeResult rt = applyRealtime(args.rt_priority);
    if (rt.requested) {
      if (rt.granted && rt.memory_locked) {
        spdlog::info("{}: {}", name, rt.message);
      } else {
        spdlog::warn("{}: {}", name, rt.message);
      }
    }
    return body(args);
  } catch (const model::ConfigError& e) {
    std::cerr << name << ": config error: " << e.what() << std::endl;
  } catch (const dds::DdsError& e) {
    std::cerr << name << ": DDS error: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << std::endl;
  }
  return 1;
}

long long monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace pkm::svc
