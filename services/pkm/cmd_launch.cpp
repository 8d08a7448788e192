// pkm launch sim | can-sim: the whole stack on one machine, with prefixed logs, clean Ctrl-C
// shutdown and, with --demo, a tracking / latency demo with a report.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_fastdds_workaround.hpp"
#include "dds_message_json.hpp"
#include "dds_stack_readiness.hpp"
#include "launch_binaries.hpp"
#include "launch_demo.hpp"
#include "pkm/dds/security.hpp"
#include "pkm/dds/shm_cleanup.hpp"
#include "pkm/process/child_set.hpp"
#include "pkm/process/cpus.hpp"
#include "pkm/sim/plant_interface.hpp"
#include "stack_client_names.hpp"
#include "stack_priorities.hpp"

namespace pkm::cli {

using process::ChildEvent;
using process::ChildSet;
using process::ChildSpec;
using process::describeStatus;

void declareLaunch(CLI::App& c) {
  cmdline::setProse(
      c,
      "sim starts the simulated stack: pkm-sim-gateway, pkm-estimator, pkm-controller and\n"
      "pkm-supervisor, each with --config, --dds-profiles, --domain (and --lockstep).\n"
      "can-sim starts the same stack through the CAN path: pkm-drive-emulator (one CiA 402\n"
      "drive per actuated joint, and the plant, on a CAN bus) and pkm-drive-gateway in place\n"
      "of the sim gateway (e.g. --config deploy/config/four-chain-can.yaml: four drives, 800 Hz).\n"
      "Every line a service prints is prefixed with its name ([gateway], [estimator],\n"
      "[controller], [supervisor], [emulator]); pkm's own lines with [launch]. Once every\n"
      "service's writers and command readers are matched and the supervisor has published its\n"
      "state, pkm prints the line '[launch] stack up: ...' (wait for it in scripts, or run\n"
      "pkm status --wait-ready).\n\n"
      "Ctrl-C / SIGTERM / SIGHUP are forwarded to every service (SIGHUP as SIGTERM), the\n"
      "emulator last, once the others have exited (the gateway disables the drives on a bus\n"
      "that is still there); services that have not exited after --grace seconds (a second\n"
      "Ctrl-C cuts it short) are killed with SIGKILL, and then `fastdds shm clean` removes\n"
      "their shared-memory files. Each service runs in its own process group and gets SIGTERM\n"
      "if pkm itself dies, so nothing is left behind. If the gateway (or the emulator) dies,\n"
      "the stack is stopped (it is the clock and the last line of defence; exit 1); if another\n"
      "service dies, pkm reports it and keeps the rest running (exit 1 at the end). Exit 0 when\n"
      "every service exited cleanly.\n\n"
      "The DDS options go to every service and to pkm's own observer. With --security every\n"
      "service takes part with its own identity (gateway, estimator, ...), the observer and the\n"
      "demo with --identity. With --ros2-names every other participant must use them too.\n");
  cmdline::positional(c, "target", "sim|can-sim", "what to launch");
  cmdline::value(c, "config", "FILE", "mechanism YAML")
      ->envname("PKM_CONFIG")
      ->default_str("the source tree's deploy/config/hkust-rig.yaml; can-sim: hkust-rig-can.yaml");
  cmdline::flag(c, "lockstep", "lock-step simulation (the *_lockstep profiles: deeper history)");
  cmdline::value(c, "rt-priority", "N",
                 "SCHED_FIFO priority of the cyclic services (gateway, estimator, controller, "
                 "emulator; the supervisor gets N-10, and the estimator N-2 when --cpus puts it "
                 "on one CPU with the controller), with memory locked; 0 for normal "
                 "scheduling. Refused (no CAP_SYS_NICE): a warning, and the services run with "
                 "normal scheduling")
      ->default_str(
          "80 in real-time mode, 0 with --lockstep (a simulation running flat out at "
          "RT priority would starve the machine)");
  cmdline::value(c, "cpus", "auto|none|G:R",
                 "where the services run: auto puts the gateway on the last CPU pkm may use and "
                 "the estimator, controller and supervisor together on the one before it (the "
                 "loop's middle hop then stays on one CPU; the emulator is not placed; one CPU: "
                 "nothing placed); G:R the gateway on CPU list G and the others on R, as "
                 "taskset -c writes them (e.g. 3:2 or 3:1-2); none leaves it to the kernel")
      ->default_str(
          "auto with SCHED_FIFO (--rt-priority above 0, and granted here), none otherwise");
  cmdline::value(c, "plant", "model|mujoco",
                 "sim: the sim gateway's plant, the project's model of the mechanism or MuJoCo "
                 "built from the same config")
      ->default_str("model");
  cmdline::value(c, "transport", "SPEC",
                 "can-sim: the CAN bus, unix:PATH or socketcan:IFACE (e.g. a vcan)")
      ->default_str("a socket in a fresh directory under $TMPDIR");
  cmdline::flag(c, "demo",
                "once the stack is up: enable, run a circle (centre 0.30,0.0 m, radius 0.08 m, "
                "1 Hz), collect ControllerStatus / DriveStatus / ee_state, print the tracking "
                "and latency report, write it to --out, stop the stack; exit 1 if the "
                "trajectory is rejected, no samples come, or the RMS error is above "
                "--error-bound");
  cmdline::value(c, "out", "DIR",
                 "demo output: report.json, tracking_error.csv, ee_state.csv, "
                 "tracking_error.png")
      ->default_str("out/demo");
  cmdline::value(c, "demo-duration", "S", "seconds of the circle, gateway clock")->default_str("3");
  cmdline::value(c, "error-bound", "M", "RMS tracking error bound of the demo in metres")
      ->default_str("0.01");
  cmdline::value(c, "services", "LIST",
                 "start only these of gateway,estimator,controller,supervisor (can-sim: and "
                 "emulator)");
  cmdline::value(c, "bin-dir", "DIR", "take the service executables from DIR")
      ->envname("PKM_BIN_DIR")
      ->default_str("<dir of pkm>/../<service>/ in the build tree, else <dir of pkm>/");
  cmdline::value(c, "cycles", "N", "passed to the gateway: stop the stack after N cycles (exit 0)");
  cmdline::value(c, "ready-timeout", "S", "seconds to wait for 'stack up' (the demo fails after)")
      ->default_str("30");
  cmdline::value(c, "timeout", "S", "seconds per demo step (supervisor answer, verdict)")
      ->default_str("10");
  cmdline::value(c, "grace", "S", "seconds between the forwarded signal and SIGKILL")
      ->default_str("5");
  declareDdsOptions(c);
  cmdline::value(c, "dds-participant", "PROFILE",
                 "participant profile (transports, discovery) of every service and of pkm's own "
                 "observer, e.g. a site's discovery-server client profile where multicast is "
                 "absent. The other participants on the domain (pkm status, monitoring tools) "
                 "must be able to discover it")
      ->envname("PKM_DDS_PARTICIPANT")
      ->default_str("pkm_participant")
      ->group("DDS options (as for every service, services/README.md)");
}

namespace {

/// A fresh directory under $TMPDIR (else /tmp), removed with everything in it.
class TempDir {
 public:
  explicit TempDir(const std::string& stem) {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/" + stem + "-XXXXXX";
    if (mkdtemp(templ.data()) == nullptr) {
      throw std::runtime_error("cannot create a directory " + templ + ": " + std::strerror(errno));
    }
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Where the services run (--cpus): the gateway's CPUs and the estimator's, controller's and
// supervisor's; both empty: where the kernel puts them.
struct Placement {
  std::vector<int> gateway, rest;
};
const std::vector<int> kAnyCpu;

Placement placement(const std::string& how) {
  if (how == "none") return {};
  if (how == "auto") {
    const std::vector<std::vector<int>> last = process::lastCpus(2);
    if (last.empty()) return {};  // one CPU: nothing to place
    return {last[1], last[0]};
  }
  const std::string bad = "--cpus: '" + how + "' is not auto, none or G:R";
  const std::size_t colon = how.find(':');
  if (colon == std::string::npos) throw UsageError(bad + " (CPU lists, e.g. 3:2)");
  Placement p;
  try {
    p.gateway = process::parseCpuList(how.substr(0, colon));
    p.rest = process::parseCpuList(how.substr(colon + 1));
  } catch (const std::invalid_argument& e) {
    throw UsageError(bad + " (" + e.what() + ")");
  }
  for (const std::vector<int>* list : {&p.gateway, &p.rest}) {
    if (const std::vector<int> out = process::notAllowed(*list); !out.empty()) {
      throw UsageError("--cpus: '" + how + "' names CPU " + std::to_string(out.front()) +
                       ", not one pkm may use (" + process::formatCpuList(process::allowedCpus()) +
                       ")");
    }
  }
  return p;
}

struct JoinOnExit {
  std::thread& thread;
  std::atomic<bool>& stop;
  ~JoinOnExit() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

}  // namespace

int runLaunch(const Args& args) {
  if (!args.has("target")) throw UsageError("say what to launch: pkm launch sim|can-sim");
  const std::string target = args.get("target");
  if (target != "sim" && target != "can-sim") {
    throw UsageError("unknown launch target '" + target + "' (sim or can-sim)");
  }
  const bool can = target == "can-sim";
  if (!can && args.has("transport")) throw UsageError("--transport goes with can-sim");
  if (can && args.has("plant")) throw UsageError("--plant goes with sim");
  if (args.has("plant")) {
    try {
      sim::parsePlantKind(args.get("plant"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--plant: ") + e.what());
    }
  }
  const std::vector<ServiceBinary>& binaries = can ? canSimServices() : simServices();
  const bool demo = args.has("demo");
  for (const char* k : {"out", "demo-duration", "error-bound", "timeout"}) {
    if (!demo && args.has(k)) throw UsageError(std::string("--") + k + " goes with --demo");
  }
  std::set<std::string> services;  // to start
  if (args.has("services")) {
    std::string known;
    for (const auto& b : binaries) known += (known.empty() ? "" : ", ") + b.name;
    for (const auto& s : args.list("services")) {
      if (std::none_of(binaries.begin(), binaries.end(),
                       [&](const ServiceBinary& b) { return b.name == s; })) {
        throw UsageError("unknown service '" + s + "' (" + known + ")");
      }
      services.insert(s);
    }
  } else {
    for (const auto& b : binaries) services.insert(b.name);
  }
  if (demo && services.size() != binaries.size()) {
    throw UsageError(std::string("--demo needs all ") + (can ? "five" : "four") + " services");
  }
  std::set<std::string> dds_services;  // the ones StackReadiness waits for
  for (const auto& s : services) {
    if (s != "emulator") dds_services.insert(s);
  }
  int rt_priority = args.has("lockstep") ? 0 : 80;
  if (args.has("rt-priority")) {
    const std::string v = args.get("rt-priority");
    if (v.empty() || v.size() > 2 || v.find_first_not_of("0123456789") != std::string::npos) {
      throw UsageError("--rt-priority must be 0..99");
    }
    rt_priority = std::stoi(v);
  }
  // Placed by default where it was measured to pay: SCHED_FIFO (bench/README.md), and only
  // where the services will get it. Refused (a container, a user without rtprio), each would
  // run with normal scheduling, pinned: three of them on one CPU however busy it is.
  std::string placed_by_default = rt_priority > 0 ? "auto" : "none";
  std::string unplaced_why;
  if (rt_priority > 0 && !args.has("cpus")) {
    if (const int e = process::schedFifoRefusal(rt_priority); e != 0) {
      placed_by_default = "none";
      unplaced_why = "SCHED_FIFO priority " + std::to_string(rt_priority) + " is refused here (" +
                     std::strerror(e) +
                     "): the services are not placed (--cpus none) and run with normal "
                     "scheduling";
    }
  }
  const Placement cpus = placement(args.get("cpus", placed_by_default));
  std::string cycles;
  if (args.has("cycles")) {
    cycles = args.get("cycles");
    if (cycles.empty() || cycles.find_first_not_of("0123456789") != std::string::npos) {
      throw UsageError("--cycles must be a non-negative integer");
    }
    if (!services.contains("gateway")) throw UsageError("--cycles needs the gateway");
  }
  const auto ready_timeout = secondsOption(args, "ready-timeout", 30.0);
  const auto grace = secondsOption(args, "grace", 5.0);
  DemoOptions demo_options;
  demo_options.lockstep = args.has("lockstep");
  demo_options.timeout = secondsOption(args, "timeout", 10.0);
  demo_options.duration =
      static_cast<double>(secondsOption(args, "demo-duration", 3.0).count()) / 1e3;
  demo_options.out_dir = args.get("out", "out/demo");
  demo_options.error_bound = args.number("error-bound", 0.01);
  if (!(demo_options.error_bound > 0.0)) throw UsageError("--error-bound must be positive");

  const std::string config = (can && !args.has("config"))  // --config or $PKM_CONFIG
                                 ? std::filesystem::absolute(PKM_DEFAULT_CAN_CONFIG).string()
                                 : configFile(args);
  if (!std::filesystem::is_regular_file(config))
    throw std::runtime_error(config + ": config file not found");
  const std::string profiles = ddsProfiles(args);
  if (!std::filesystem::is_regular_file(profiles)) {
    throw std::runtime_error(profiles + ": DDS profiles file not found");
  }
  const int domain = ddsDomain(args);
  const std::string participant_profile = args.get("dds-participant", "");
  const std::string discovery_servers = ddsDiscoveryServers(args);
  const std::string security = ddsSecurity(args);  // each service with its own identity
  const bool ros2_names = ddsRos2Names(args);
  const std::string bin_dir = args.get("bin-dir", "");  // or $PKM_BIN_DIR
  // can-sim: the bus between the emulator and the gateway, and the emulator's control socket
  // (fault injection: pkm-drive-emulator --control PATH --send "fault 2 0x2310"). The default
  // unix socket lives in a directory of its own, removed when pkm exits.
  std::string transport = args.get("transport", "");
  std::unique_ptr<TempDir> can_dir;
  std::string control;
  if (can) {
    can_dir = std::make_unique<TempDir>("pkm-can-sim");
    if (transport.empty()) transport = "unix:" + can_dir->path() + "/can.sock";
    control = can_dir->path() + "/emulator.ctl";
  }
  std::vector<ChildSpec> specs;
  for (const auto& s : binaries) {
    if (!services.contains(s.name)) continue;
    ChildSpec spec{s.name, resolveServiceBinary(s, bin_dir), {"--config", config}};
    if (s.name == "emulator") {
      spec.args.insert(spec.args.end(), {"--transport", transport, "--control", control});
    } else {
      spec.args.insert(spec.args.end(),
                       {"--dds-profiles", profiles, "--domain", std::to_string(domain)});
      if (!participant_profile.empty()) {
        spec.args.insert(spec.args.end(), {"--dds-participant", participant_profile});
      }
      if (!discovery_servers.empty()) {
        spec.args.insert(spec.args.end(), {"--discovery-server", discovery_servers});
      }
      if (!security.empty()) {
        spec.args.insert(spec.args.end(), {"--security", security, "--identity", s.name});
      }
      if (ros2_names) spec.args.push_back("--ros2-names");
      if (args.has("dds-statistics")) spec.args.push_back("--dds-statistics");
      if (args.has("lockstep")) spec.args.push_back("--lockstep");
      if (can && s.name == "gateway") spec.args.insert(spec.args.end(), {"--transport", transport});
    }
    const std::vector<int>& where =
        s.name == "gateway" ? cpus.gateway : (s.name == "emulator" ? kAnyCpu : cpus.rest);
    if (!where.empty())
      spec.args.insert(spec.args.end(), {"--cpus", process::formatCpuList(where)});
    const int prio = stack_client::servicePriority(s.name, rt_priority, cpus.rest.size() == 1);
    if (prio > 0) spec.args.insert(spec.args.end(), {"--rt-priority", std::to_string(prio)});
    if (s.name == "gateway" && args.has("plant")) {
      spec.args.insert(spec.args.end(), {"--plant", args.get("plant")});
    }
    if (s.name == "gateway" && !cycles.empty()) {
      spec.args.push_back("--cycles");
      spec.args.push_back(cycles);
    }
    specs.push_back(std::move(spec));
  }

  if (!security.empty()) {  // a bad file: one line and exit 1 before anything starts
    dds::ParticipantOptions own;
    own.security_dir = security;
    own.identity = args.get("identity", "");
    dds::checkSecurityFiles(dds::securityFiles(security, dds::resolveSecurity(own).identity));
    for (const auto& spec : specs) {
      if (spec.name != "emulator") dds::checkSecurityFiles(dds::securityFiles(security, spec.name));
    }
  }
  prebuildDdsTypes();  // before the observer's participant (dds_fastdds_workaround.hpp)
  ChildSet children;   // blocks the signals: before any thread exists
  if (!unplaced_why.empty()) children.log(unplaced_why, true);
  if (!cpus.gateway.empty()) {
    std::string rest;
    for (const auto& spec : specs) {
      if (spec.name != "gateway" && spec.name != "emulator")
        rest += (rest.empty() ? "" : ", ") + spec.name;
    }
    children.log("CPUs: gateway " + process::formatCpuList(cpus.gateway) +
                 (rest.empty() ? "" : "; " + rest + " " + process::formatCpuList(cpus.rest)));
  }
  // The killed processes could not remove their Fast DDS shared-memory segments and ports.
  children.setAfterKill([&children](const std::vector<pid_t>& killed) {
    const dds::KilledCleanup r = dds::cleanAfterKill(killed);
    if (r.shm_cleaned) {
      children.log("cleaned the killed processes' shared memory (fastdds shm clean)");
    } else {
      children.log("could not run `fastdds shm clean` (" + r.shm_clean_status +
                       "): /dev/shm/fastrtps_* of the killed processes may remain",
                   true);
    }
    if (r.data_sharing_removed > 0) {
      children.log("removed " + std::to_string(r.data_sharing_removed) +
                   " data-sharing segment(s) of the killed processes " +
                   "(/dev/shm/fast_datasharing_*)");
    }
  });
  for (const auto& spec : specs) {
    const pid_t pid = children.start(spec);
    std::string line = spec.name + " (pid " + std::to_string(pid) + "): " + spec.path;
    for (const auto& a : spec.args) line += " " + a;
    children.log(line);
  }

  std::atomic<bool> stop{false};
  std::atomic<bool> observer_done{false};
  std::atomic<int> demo_rc{-1};
  std::thread observer([&] {
    const DemoLog log = [&](const std::string& l, bool e) { children.log(l, e); };
    std::string failure;
    try {
      dds::ParticipantOptions po;
      po.profiles_file = profiles;
      po.participant_profile = participant_profile;
      po.domain = domain;
      po.name = "pkm-launch";
      po.discovery_servers = discovery_servers;
      po.discovery_role = dds::DiscoveryRole::kSuperClient;
      po.security_dir = security;
      po.identity = args.get("identity", "");
      children.log(dds::securityNotice(po));
      po.ros2_names = ros2_names;
      po.statistics = args.has("dds-statistics");
      dds::Participant participant(po);
      bool up = false;
      {
        StackReadiness ready(participant, dds_services);
        up = ready.waitReady(ready_timeout, &stop);
        if (up) {
          std::string names;
          for (const auto& s : specs) names += (names.empty() ? "" : ", ") + s.name;
          const auto& st = ready.supervisorState();
          children.log("stack up: " + names + " on domain " + std::to_string(domain) +
                       (st ? std::string(" (supervisor mode ") + modeName(st->mode()) + ")" : ""));
        } else if (!stop) {
          std::string missing;
          for (const auto& m : ready.missing()) missing += (missing.empty() ? "" : ", ") + m;
          failure = "stack not up after " + args.get("ready-timeout", "30") + " s: missing " +
                    missing + unansweredServers(participant);
          children.log(failure, true);
        } else {
          failure = "stopped before the stack was up";
        }
      }
      if (demo && up) demo_rc = runDemo(participant, demo_options, log, stop);
    } catch (const std::exception& e) {
      failure = e.what();
      children.log(std::string("error: ") + failure, true);
    }
    if (demo && demo_rc < 0) {
      demo_rc = 1;
      writeDemoFailure(demo_options, failure, log);
    }
    observer_done = true;
    children.wake();
  });
  JoinOnExit join{observer, stop};

  bool unexpected = false;
  bool stopping = false;
  int stop_signal = SIGINT;
  while (!stopping) {
    const ChildEvent e = children.pump(std::chrono::milliseconds(1000));
    switch (e.kind) {
      case ChildEvent::kSignal:
        stop_signal = e.signal == SIGHUP ? SIGTERM : e.signal;
        children.log(std::string("SIG") + sigabbrev_np(e.signal) + ": stopping the stack");
        stopping = true;
        break;
      case ChildEvent::kExited: {
        const bool clean = WIFEXITED(e.status) && WEXITSTATUS(e.status) == 0;
        if (e.name == "gateway" && clean && !cycles.empty()) {
          children.log("gateway finished its " + cycles + " cycles: stopping the stack");
          stopping = true;
          break;
        }
        unexpected = true;
        children.log(e.name + " exited unexpectedly (" + describeStatus(e.status) + ")", true);
        if (e.name == "gateway" || e.name == "emulator") {
          children.log("without the " + e.name +
                           (e.name == "gateway" ? " (the clock and the last line of defence)"
                                                : " (the drives and the bus)") +
                           " nothing runs: stopping the stack",
                       true);
          stopping = true;
        } else if (demo) {
          children.log("the demo cannot go on: stopping the stack", true);
          stopping = true;
        } else if (children.running() == 0) {
          stopping = true;
        } else {
          children.log("the other services keep running (Ctrl-C stops them)", true);
        }
        break;
      }
      case ChildEvent::kWake:
        if (observer_done && demo) stopping = true;
        break;
      case ChildEvent::kNone:
        break;
    }
  }
  stop = true;
  // Every service at once, then the emulator: the gateway disables the drives and stops the
  // PDOs on a bus that is still there. At once, because a service that outlives another sees
  // it go: the gateway, left running after the supervisor, latched "supervisor lost" (an error
  // line in about 1 clean stop in 5 here); the supervisor, left after the gateway, would ESTOP.
  // Both stop watching their peers once their own stop is asked for, which with one signal
  // each, sent together, comes before any peer has gone.
  const int killed = children.shutdown(stop_signal, grace, {"emulator"});
  if (observer.joinable()) observer.join();
  const bool clean = children.allExitedCleanly() && killed == 0 && !unexpected;
  const bool demo_ok = !demo || demo_rc == 0;
  if (clean && demo_ok) {
    children.log("stopped: every service exited cleanly");
    return 0;
  }
  children.log(std::string("stopped") + (clean ? "" : "; not every service exited cleanly") +
                   (demo_ok ? "" : "; the demo failed"),
               true);
  return 1;
}

}  // namespace pkm::cli
