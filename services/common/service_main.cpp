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

#include "pkm/cmdline/cmdline.hpp"

#include "pkm/model/config_loader.hpp"
#include "pkm/process/cpus.hpp"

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

CLI::Validator discoveryServerList() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          dds::parseDiscoveryServers(v, "");
        } catch (const dds::DdsError& e) {
          const std::string what = e.what();  // ": 'v' is not ..."
          return what.rfind(": ", 0) == 0 ? what.substr(2) : what;
        }
        return "";
      },
      "");
}

namespace {

// One service's command line: the common options bound to a ServiceArgs, the node's own ones
// to `extra`; its help generated from the same declarations.
struct ServiceParser {
  CLI::App app;
  ServiceArgs args;
  std::string cpu_list;  // --cpus as written
  std::map<std::string, std::string> extra;
  std::map<std::string, CLI::Option*> extra_options;

  ServiceParser(const char* name, const ServiceHelp& help) {
    cmdline::setUp(app, name, help.summary, "",
                   *help.usage != '\0' ? help.usage : "--config FILE [options]");
    for (const ServiceOption& o : help.options) {
      extra_options[o.name] = cmdline::value(app, o.name, extra[o.name], o.value_name, o.help);
    }
    const std::string common = "common options (services/README.md)";
    using cmdline::value;
    ServiceArgs& a = args;
    value(app, "config", a.config, "FILE",
          "mechanism YAML (deploy/config/hkust-rig.yaml) with the nodes' optional sections")
        ->required()
        ->group(common);
    value(app, "dds-profiles", a.dds_profiles, "FILE", "Fast DDS XML profiles")
        ->envname("PKM_DDS_PROFILES")
        ->default_str("deploy/dds/pkm-profiles.xml")
        ->group(common);
    value(app, "dds-participant", a.dds_participant, "P", "participant profile")
        ->envname("PKM_DDS_PARTICIPANT")
        ->default_str("pkm_participant")
        ->group(common);
    value(app, "domain", a.domain, "N", "DDS domain id 0..232")
        ->envname("PKM_DDS_DOMAIN")
        ->default_str("0")
        ->check(cmdline::integerIn(0, 232, "a domain id 0..232"))
        ->group(common);
    value(app, "security", a.security, "DIR",
          "DDS Security from a deploy/security/make-pki.sh directory (none: unsecured, said at "
          "start-up)")
        ->envname("PKM_SECURITY")
        ->group(common);
    value(app, "identity", a.identity, "NAME", "the identity in it")
        ->envname("PKM_IDENTITY")
        ->default_str("the role")
        ->group(common);
    value(app, "discovery-server", a.discovery_servers, "IP:PORT[;IP:PORT]",
          "Fast DDS Discovery Server(s) instead of multicast")
        ->envname("PKM_DISCOVERY_SERVER")
        ->default_str("$ROS_DISCOVERY_SERVER")
        ->check(discoveryServerList())
        ->group(common);
    app.add_flag("--dds-statistics", a.dds_statistics,
                 "Fast DDS statistics writers (also $PKM_DDS_STATISTICS=1)")
        ->disable_flag_override()
        ->group(common);
    app.add_flag("--ros2-names", a.ros2_names,
                 "ROS 2 names: topics rt/pkm/..., types pkm::msg::dds_::X_ (also "
                 "$PKM_ROS2_NAMES=1)")
        ->disable_flag_override()
        ->group(common);
    app.add_flag("--lockstep", a.lockstep, "lock-step simulation profiles for the cyclic topics")
        ->disable_flag_override()
        ->group(common);
    value(app, "cycles", a.cycles, "N", "(sim gateway) stop after N cycles (0: until signalled)")
        ->check(
            cmdline::integerIn(0, std::numeric_limits<long long>::max(), "a non-negative integer"))
        ->group(common);
    value(app, "rt-priority", a.rt_priority, "N",
          "SCHED_FIFO priority 1..99 of the cycle thread (its DDS threads one below), memory "
          "locked (0: normal)")
        ->check(cmdline::integerIn(0, 99, "a priority 0..99"))
        ->group(common);
    value(app, "cpus", cpu_list, "LIST",
          "the CPUs every thread of the service runs on, as taskset -c: 1, 0,2 or 2-3")
        ->default_str("any")
        ->check(usableCpuList())
        ->group(common);
  }

  ServiceArgs parse(int argc, char** argv) {
    cmdline::parse(app, argc, argv);
    const CLI::Option* servers = app.get_option("--discovery-server");
    if (servers->count() > 0) {
      args.discovery_source =
          cmdline::sourceOf(*servers, std::vector<std::string>(argv + 1, argv + argc));
    }
    for (const auto& [key, option] : extra_options) {
      if (option->count() > 0) args.extra[key] = extra[key];
    }
    if (!cpu_list.empty()) args.cpus = process::parseCpuList(cpu_list);  // checked above
    return args;
  }
};

ServiceHelp helpWithOptions(const std::set<std::string>& extra_values) {
  ServiceHelp help;
  for (const std::string& name : extra_values) help.options.push_back({name.c_str(), "VALUE", ""});
  return help;
}

}  // namespace

ServiceArgs parseServiceArgs(int argc, char** argv, const std::set<std::string>& extra_values) {
  ServiceParser parser("service", helpWithOptions(extra_values));
  return parser.parse(argc, argv);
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
  o.discovery_source = args.discovery_source;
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

namespace {
int g_cycle_priority = 0;  // what enterCycle() lifts the cycle thread to (0: nothing)
}  // namespace

bool everyThreadAlike(const ServiceArgs& args, const std::vector<int>& allowed_cpus) {
  return !args.security.empty() && allowed_cpus.size() == 1;
}

RealtimeResult applyRealtime(int priority, bool every_thread_alike) {
  RealtimeResult r;
  if (priority <= 0) return r;
  r.requested = true;
  // Lock first: page faults in the cycle are the commonest latency source after scheduling.
  r.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const int lock_errno = r.memory_locked ? 0 : errno;
  sched_param sp{};
  sp.sched_priority = std::min(priority, sched_get_priority_max(SCHED_FIFO));
  const int cycle = sp.sched_priority;
  if (!every_thread_alike) {
    sp.sched_priority = std::max(cycle - 1, sched_get_priority_min(SCHED_FIFO));  // DDS threads
  }
  r.granted = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  const int sched_errno = r.granted ? 0 : errno;
  if (r.granted && every_thread_alike) {
    g_cycle_priority = 0;  // enterCycle(): the cycle stays with its DDS threads
    r.message = "real-time: SCHED_FIFO priority " + std::to_string(cycle) +
                " for every thread, its DDS threads alike (secured, on one CPU)";
  } else if (r.granted) {
    g_cycle_priority = cycle;
    r.message = "real-time: SCHED_FIFO priority " + std::to_string(cycle) + " (its DDS threads " +
                std::to_string(sp.sched_priority) + ")";
  } else {
    r.message = "real-time: SCHED_FIFO priority " + std::to_string(cycle) + " refused (" +
                std::strerror(sched_errno) + "); running with normal scheduling";
  }
  r.message += r.memory_locked
                   ? ", memory locked"
                   : std::string(", memory not locked (") + std::strerror(lock_errno) + ")";
  return r;
}

CLI::Validator usableCpuList() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        std::vector<int> cpus;
        try {
          cpus = process::parseCpuList(v);
        } catch (const std::invalid_argument& e) {
          return "'" + v + "' is not a CPU list (" + e.what() + ")";
        }
        if (const std::vector<int> bad = process::notAllowed(cpus); !bad.empty()) {
          return "'" + v + "' is not a CPU list this process may use (CPU " +
                 std::to_string(bad.front()) + " is not one of " +
                 process::formatCpuList(process::allowedCpus()) + ")";
        }
        return "";
      },
      "");
}

std::string applyCpus(const std::vector<int>& cpus) {
  if (cpus.empty()) return "";
  if (const int e = process::pinTo(cpus); e != 0) {
    throw std::runtime_error("--cpus " + process::formatCpuList(cpus) +
                             " refused: " + std::strerror(e));
  }
  return "CPUs " + process::formatCpuList(cpus) + " (every thread)";
}

void enterCycle() {
  if (g_cycle_priority <= 0) return;
  sched_param sp{};
  sp.sched_priority = g_cycle_priority;
  // Granted at priority - 1 already; a limit of exactly that (RLIMIT_RTPRIO) refuses this.
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    spdlog::warn(
        "real-time: the cycle thread's SCHED_FIFO priority {} refused ({}); it keeps its DDS "
        "threads' priority",
        g_cycle_priority, std::strerror(errno));
  }
}

std::string serviceUsage(const char* name, const ServiceHelp& help) {
  return cmdline::help(ServiceParser(name, help).app);
}

int runService(const char* name, const ServiceHelp& help, int argc, char** argv,
               const std::function<int(const ServiceArgs&)>& body) {
  if (cmdline::helpWanted(std::vector<std::string>(argv + 1, argv + argc))) {
    std::cout << serviceUsage(name, help);
    return 0;
  }
  spdlog::set_pattern("%H:%M:%S.%e %l %v");
  ServiceArgs args;
  try {
    args = ServiceParser(name, help).parse(argc, argv);
  } catch (const cmdline::UsageError& e) {
    std::cerr << name << ": " << e.what() << " (see " << name << " --help)" << std::endl;
    return 2;
  }
  try {
    installSignalHandlers();
    if (const std::string pinned = applyCpus(args.cpus); !pinned.empty()) {
      spdlog::info("{}: {}", name, pinned);
    }
    const RealtimeResult rt =
        applyRealtime(args.rt_priority, everyThreadAlike(args, process::allowedCpus()));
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
