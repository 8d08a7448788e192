// pkm status: a live view of the running stack, or one snapshot (--once / --json), or a wait
// until the stack is up (--wait-ready).

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_message_json.hpp"
#include "dds_stack_readiness.hpp"
#include "dds_topic_monitor.hpp"
#include "dds_topic_table.hpp"
#include "gateway_safety.hpp"
#include "pkm/model/config_loader.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

void declareStatus(CLI::App& c) {
  cmdline::setSynopsis(c,
                       "[--once | --json] [--window S] [--lockstep] [options]\n"
                       "       pkm status --wait-ready [--timeout S] [--services LIST] [options]");
  cmdline::setProse(
      c,
      "Subscribes to all nine topics and shows the supervisor's mode and reason, the rate of\n"
      "every topic measured from the samples received over the last second, the deadline\n"
      "misses counted by this monitor's readers (the topics' own reader profiles, *_lockstep_*\n"
      "with --lockstep, which have no deadline), the controller's tracking error, sigma_min of\n"
      "G^T (supervisor and estimator), the drive states and the gateway's loop latency.\n"
      "On a terminal it redraws about 5 times a second until Ctrl-C; otherwise it prints a\n"
      "snapshot every second.\n");
  cmdline::flag(c, "once", "one snapshot after --window seconds of listening");
  cmdline::value(c, "window", "S", "how long --once listens")->default_str("1");
  declareJson(c, "that snapshot as JSON");
  cmdline::flag(c, "lockstep", "the stack runs in lock-step (reader profiles *_lockstep_reader)");
  cmdline::flag(c, "wait-ready",
                "exit 0 as soon as the stack is up (every service's writers matched, its command "
                "readers matched, a SupervisorState received), 1 with what is missing after "
                "--timeout seconds");
  cmdline::value(c, "timeout", "S", "with --wait-ready: how long to wait")->default_str("30");
  cmdline::value(c, "services", "LIST", "with --wait-ready: the services that must be up")
      ->default_str("gateway,estimator,controller,supervisor");
  declareStackConfig(c, "for the joint names");
  declareDdsOptions(c);
}

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onStatusSignal(int) {
  g_stop = true;
}

struct Snapshot {
  Json json;
  std::string text;
};

std::string jointName(int j, int n) {
  return n > 0 ? model::jointName(j, n) : std::to_string(j);
}

template <class T>
Json latestJson(const TopicMonitor& m, const std::string& key) {
  const auto s = m.latest<T>(key);
  return s ? toJson(*s) : Json(nullptr);
}

Snapshot snapshot(const TopicMonitor& mon, int domain, int n) {
  Snapshot snap;
  Json& j = snap.json;
  j["domain"] = domain;
  j["supervisor"] = latestJson<msg::SupervisorState>(mon, "supervisor_state");
  j["controller"] = latestJson<msg::ControllerStatus>(mon, "controller_status");
  j["singularity"] = latestJson<msg::SingularityStatus>(mon, "singularity");
  j["drive_status"] = latestJson<msg::DriveStatus>(mon, "drive_status");
  const auto ee = mon.latest<msg::EndEffectorState>("ee_state");
  j["ee_state"] = ee ? Json{{"valid", ee->valid()},
                            {"x", ee->x()},
                            {"y", ee->y()},
                            {"sigma_min", ee->sigma_min()},
                            {"condition", ee->condition()},
                            {"residual", ee->residual()}}
                     : Json(nullptr);
  Json topics = Json::array();
  for (const auto& t : topicTable()) {
    const TopicStats s = mon.stats(t.short_name);
    topics.push_back({{"topic", t.name},
                      {"rate_hz", s.rate_hz},
                      {"samples", s.samples},
                      {"deadline_missed", s.deadline_missed},
                      {"writers", s.writers}});
  }
  j["topics"] = topics;

  std::ostringstream o;
  char buf[512];
  const auto sup = mon.latest<msg::SupervisorState>("supervisor_state");
  if (sup) {
    std::string active;
    for (int k : sup->active_joints()) active += (active.empty() ? "" : ",") + jointName(k, n);
    std::snprintf(buf, sizeof buf,
                  "supervisor   %-9s %s\n             active %s  accepted %u  rejected %u\n",
                  modeName(sup->mode()), sup->reason().to_string().c_str(),
                  active.empty() ? "none" : active.c_str(), sup->accepted_trajectory(),
                  sup->rejected_trajectory());
    o << buf;
  } else {
    o << "supervisor   (no SupervisorState on domain " << domain << ")\n";
  }
  if (const auto c = mon.latest<msg::ControllerStatus>("controller_status")) {
    std::snprintf(buf, sizeof buf,
                  "controller   %-9s trajectory %u  error (%+.3f, %+.3f) mm  rms %.3f mm  max %.3f "
                  "mm  saturated %llu\n",
                  modeName(c->mode()), c->trajectory_id(), c->error_x() * 1e3, c->error_y() * 1e3,
                  c->rms_error() * 1e3, c->max_error() * 1e3,
                  static_cast<unsigned long long>(c->saturated_cycles()));
    o << buf;
  } else {
    o << "controller   (no ControllerStatus)\n";
  }
  const auto sg = mon.latest<msg::SingularityStatus>("singularity");
  if (sg || ee) {
    o << "singularity ";
    if (sg) {
      std::snprintf(buf, sizeof buf, " sigma_min %.3f rad/m (warn %.3f, hold %.3f)%s%s",
                    sg->sigma_min(), sg->sigma_warn(), sg->sigma_hold(),
                    sg->warning() ? " WARNING" : "", sg->hold() ? " HOLD" : "");
      o << buf;
    }
    if (ee) {
      std::snprintf(buf, sizeof buf, "  ee (%.4f, %.4f) m%s sigma_min %.3f residual %.2g rad",
                    ee->x(), ee->y(), ee->valid() ? "" : " INVALID", ee->sigma_min(),
                    ee->residual());
      o << buf;
    }
    o << "\n";
  } else {
    o << "singularity  (no SingularityStatus / EndEffectorState)\n";
  }
  if (const auto d = mon.latest<msg::DriveStatus>("drive_status")) {
    o << "drives      ";
    for (std::size_t k = 0; k < d->joint().size() && k < d->state().size(); ++k) {
      o << " " << jointName(d->joint()[k], n) << " " << driveStateName(d->state()[k]);
    }
    std::snprintf(
        buf, sizeof buf,
        "%s  rejected %llu\nlatency      p50 %.0f us  p99 %.0f us  p99.9 %.0f us  max %.0f "
        "us  late %llu of %llu cycles\n",
        d->watchdog_tripped() ? "  WATCHDOG" : "",
        static_cast<unsigned long long>(d->rejected_commands()), d->latency_p50_us(),
        d->latency_p99_us(), d->latency_p999_us(), d->latency_max_us(),
        static_cast<unsigned long long>(d->late_cycles()),
        static_cast<unsigned long long>(d->cycles()));
    o << buf;
    if (d->last_rejection().size() > 0) {
      o << "rejection    last: "
        << svc::describeRejection(d->last_rejection().to_string(), d->last_rejected_command_cycle(),
                                  d->last_rejection_cycle())
        << "\n";
    }
  } else {
    o << "drives       (no DriveStatus)\n";
  }
  std::snprintf(buf, sizeof buf, "\n%-24s %10s %10s %9s %8s\n", "topic", "rate Hz", "samples",
                "deadline", "writers");
  o << buf;
  for (const auto& t : topics) {
    std::snprintf(buf, sizeof buf, "%-24s %10.1f %10llu %9llu %8d\n",
                  t["topic"].get<std::string>().c_str(), t["rate_hz"].get<double>(),
                  t["samples"].get<unsigned long long>(),
                  t["deadline_missed"].get<unsigned long long>(), t["writers"].get<int>());
    o << buf;
  }
  snap.text = o.str();
  return snap;
}

int waitReady(const Args& args) {
  const auto timeout = secondsOption(args, "timeout", 30.0);
  std::set<std::string> services(stackServices().begin(), stackServices().end());
  if (args.has("services")) {
    services.clear();
    for (const auto& s : args.list("services")) {
      if (std::find(stackServices().begin(), stackServices().end(), s) == stackServices().end()) {
        throw UsageError("unknown service '" + s +
                         "' (gateway, estimator, controller, supervisor)");
      }
      services.insert(s);
    }
  }
  dds::Participant participant(participantOptions(args, "pkm-status"));
  StackReadiness ready(participant, services);
  if (ready.waitReady(timeout, &g_stop)) {
    const auto& s = ready.supervisorState();
    std::printf("stack up (supervisor mode %s)\n", s ? modeName(s->mode()) : "-");
    return 0;
  }
  std::string missing;
  for (const auto& m : ready.missing()) missing += (missing.empty() ? "" : ", ") + m;
  throw std::runtime_error("stack not up after " + args.get("timeout", "30") + " s on domain " +
                           std::to_string(participant.domain()) + ": missing " + missing +
                           unansweredServers(participant));
}

}  // namespace

int runStatus(const Args& args) {
  std::signal(SIGINT, onStatusSignal);
  std::signal(SIGTERM, onStatusSignal);
  if (args.has("wait-ready")) return waitReady(args);
  if (args.has("timeout") || args.has("services")) {
    throw UsageError("--timeout and --services go with --wait-ready");
  }
  const bool lockstep = args.has("lockstep");
  const bool json = args.has("json");
  const bool once = json || args.has("once");
  const auto window = secondsOption(args, "window", 1.0);
  int n = 0;
  try {
    n = model::loadMechanism(configFile(args)).numChains();
  } catch (const std::exception&) {
    if (args.has("config")) throw;
  }
  dds::Participant participant(participantOptions(args, "pkm-status"));
  TopicMonitor mon(participant);
  // The topics' own reader profiles, so that the deadline counters mean something.
  for (const auto& t : topicTable()) {
    const std::string profile = t.profile("reader", lockstep);
    visitTopicType(t, [&](auto tag) {
      using T = typename decltype(tag)::type;
      mon.add<T>(t.short_name, t.name, profile);
      return 0;
    });
  }
  if (once) {
    const auto until = std::chrono::steady_clock::now() + window;
    while (!g_stop && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const Snapshot s = snapshot(mon, participant.domain(), n);
    if (json)
      std::cout << s.json.dump(2) << "\n";
    else
      std::cout << s.text;
    return 0;
  }
  const bool tty = isatty(STDOUT_FILENO) == 1;
  const auto period = std::chrono::milliseconds(tty ? 200 : 1000);
  auto next = std::chrono::steady_clock::now() + period;
  while (!g_stop) {
    std::this_thread::sleep_until(next);
    next += period;
    const Snapshot s = snapshot(mon, participant.domain(), n);
    if (tty) {
      std::cout << "\x1b[H\x1b[2J"
                << "pkm status  domain " << participant.domain() << (lockstep ? "  lock-step" : "")
                << "  (Ctrl-C to quit)\n\n"
                << s.text << std::flush;
    } else {
      std::cout << s.text << "\n" << std::flush;
    }
  }
  return 0;
}

}  // namespace pkm::cli
