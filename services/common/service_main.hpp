#pragma once
// What every service main shares: the common arguments, SIGINT/SIGTERM handling, one-line
// start-up errors, and logging set up at configure time (spdlog, never in the cycle).

#include <atomic>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pkm/dds/participant.hpp"

namespace pkm::svc {

struct ServiceArgs {
  std::string config;           ///< --config FILE (mechanism YAML with optional node sections)
  std::string dds_profiles;     ///< --dds-profiles FILE (empty: the default)
  std::string dds_participant;  ///< --dds-participant PROFILE (empty: the default)
  int domain = -1;              ///< --domain N (-1: $PKM_DDS_DOMAIN, else 0)
  /// --discovery-server IP:PORT[;IP:PORT] (empty: $PKM_DISCOVERY_SERVER, else
  /// $ROS_DISCOVERY_SERVER, else multicast discovery)
  std::string discovery_servers;
  std::string discovery_source;  ///< "--discovery-server" or "PKM_DISCOVERY_SERVER"
  std::string security;          ///< --security DIR (make-pki.sh; empty: $PKM_SECURITY, else off)
  std::string identity;         ///< --identity NAME (empty: $PKM_IDENTITY, else the service's role)
  bool lockstep = false;        ///< --lockstep
  bool dds_statistics = false;  ///< --dds-statistics (also $PKM_DDS_STATISTICS=1)
  bool ros2_names = false;      ///< --ros2-names: rt/pkm/... topics (also $PKM_ROS2_NAMES=1)
  long long cycles = 0;         ///< --cycles N (sim gateway; 0: until signalled)
  int rt_priority = 0;          ///< --rt-priority N: SCHED_FIFO priority 1..99 (0: normal)
  std::vector<int> cpus;        ///< --cpus LIST: every thread on these CPUs (empty: any)
  std::map<std::string, std::string> extra;  ///< node-specific --key value options
};

/// A node's own value option: --name VALUE  help (in ServiceArgs::extra when given).
struct ServiceOption {
  const char* name;        ///< "controller"
  const char* value_name;  ///< "KIND"
  const char* help;        ///< one sentence; the help wraps it
};

/// Parses the common arguments plus the node's own value options (pkm::cmdline: CLI11, the
/// services' and pkm's one parser; $PKM_DDS_DOMAIN, $PKM_DDS_PROFILES, $PKM_DDS_PARTICIPANT,
/// $PKM_DISCOVERY_SERVER, $PKM_SECURITY and $PKM_IDENTITY are the defaults of their options);
/// throws cmdline::UsageError (a std::runtime_error) in one line.
ServiceArgs parseServiceArgs(int argc, char** argv, const std::set<std::string>& extra_values);

/// A CLI11 check of a Discovery Server list as libs/dds reads it (IP:PORT[;IP:PORT]).
CLI::Validator discoveryServerList();

/// Outcome of asking for real-time scheduling.
struct RealtimeResult {
  bool requested = false;
  bool granted = false;        ///< SCHED_FIFO in force
  bool memory_locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string message;         ///< one line for the start-up log
};

/// Locks memory and switches the calling thread to SCHED_FIFO at `priority` - 1 (1..98; 1 for
/// priority 1). Call it before the participant exists: the threads Fast DDS creates later
/// inherit that policy and priority. Then enterCycle() lifts the thread that runs the cycle
/// to `priority` itself, one above every thread of its own participant: a Fast DDS thread
/// busy on the same CPU (discovery, timers, a receive thread) cannot hold the cycle back,
/// and the receive threads stay real-time, above everything with normal scheduling.
///
/// `every_thread_alike` (runService: DDS Security, and one CPU for the whole process) puts
/// every thread at `priority` and enterCycle() lifts nothing. A secured write runs OpenSSL on
/// the cycle thread. With its receive threads one below it on the same CPU, the secured
/// gateway's cycle spun for good in pthread_rwlock_wrlock under OpenSSL (seen in gdb), while
/// a receive thread inside OpenSSL too was runnable and never ran (2 of 40 real-time secured
/// demos). Among equals none is preempted by another, and a thread preempted by a higher one
/// resumes before its equals, so no thread waits on the CPU halfway through a lock step while
/// another spins on it (0 of 80 demos so).
///
/// Refusal (EPERM without CAP_SYS_NICE, for example) is not an error: the node runs with
/// normal scheduling and says so. priority 0 does nothing.
RealtimeResult applyRealtime(int priority, bool every_thread_alike = false);

/// Whether a service gives every thread one priority (applyRealtime): secured, on one CPU.
bool everyThreadAlike(const ServiceArgs& args, const std::vector<int>& allowed_cpus);

/// The calling thread (the node's cycle) to the priority applyRealtime() was asked for;
/// nothing when it was not granted; refused (a RLIMIT_RTPRIO of priority - 1), one warning.
/// Call it once the node (its participant) exists.
void enterCycle();

/// A CLI11 check of a CPU list this process may use ("1", "0,2-3": process::parseCpuList).
CLI::Validator usableCpuList();

/// Every thread of the process from now on on `cpus` (--cpus; nothing when empty): call it
/// before the participant exists, as applyRealtime(). One line for the start-up log ("" when
/// empty); throws std::runtime_error if the kernel refuses.
std::string applyCpus(const std::vector<int>& cpus);

/// Set by SIGINT / SIGTERM.
const std::atomic<bool>& stopFlag();
void installSignalHandlers();

/// The profile name of a cyclic topic in this mode: "<topic>_<role>" or
/// "<topic>_lockstep_<role>".
std::string cyclicProfile(const std::string& topic, const std::string& role, bool lockstep);

/// The participant options of service `name` ("pkm-sim-gateway"); its default DDS Security
/// identity is its role ("gateway", "estimator", ...). Logs securityNotice() once.
dds::ParticipantOptions participantOptions(const ServiceArgs& args, const std::string& name);

/// The DDS Security identity of a service: "pkm-sim-gateway" and "pkm-drive-gateway" ->
/// "gateway", "pkm-estimator" -> "estimator".
std::string serviceIdentity(const std::string& name);

/// What a service's `--help` says beside the common arguments, and its own options.
struct ServiceHelp {
  const char* summary = "";  ///< what the process does, one line
  const char* usage = "";    ///< the synopsis after the name ("" : "--config FILE [options]")
  std::vector<ServiceOption> options;  ///< the node's own value options
};

/// The full `--help` text of a service, generated from its declared options (pkm::cmdline):
/// synopsis, summary, own and common options.
std::string serviceUsage(const char* name, const ServiceHelp& help);

/// `--help` / `-h` anywhere: prints serviceUsage() on stdout and returns 0, nothing started.
/// A usage error (unknown option, missing or bad value, no --config): one line on stderr,
/// exit code 2. Then runs body() and turns any exception into one line on stderr, exit code 1.
int runService(const char* name, const ServiceHelp& help, int argc, char** argv,
               const std::function<int(const ServiceArgs&)>& body);

/// Monotonic clock, ns.
long long monotonicNs();

/// How long a watched peer may go without a sample before it counts as lost when liveliness
/// does not say it is alive (dds::writersAlive): three of the supervisor's 10 Hz heartbeats,
/// and above the sim gateway's 0.2 s lock-step timeout.
inline constexpr long long kPeerSilenceNs = 300'000'000LL;

/// How long the supervisor may go without a supervisor_state sample before the gateway and
/// the controller take it as lost whatever Fast DDS's liveliness says (dds::heartbeatAlive):
/// five of its 10 Hz heartbeats, the topic's deadline in pkm-profiles.xml.
inline constexpr long long kSupervisorHeartbeatSilenceNs = 500'000'000LL;

}  // namespace pkm::svc
