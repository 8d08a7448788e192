// pkm move / pkm circle: publish a Trajectory, wait for the supervisor's verdict, and with
// --wait follow it to the end in ControllerStatus and print the tracking error.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "dds_commander.hpp"
#include "dds_message_json.hpp"
#include "dds_topic_monitor.hpp"
#include "dds_tracking_recorder.hpp"
#include "stack_client_names.hpp"

namespace pkm::cli {

namespace {

void declareTrajectory(CLI::App& c, const std::string& what) {
  cmdline::setProse(
      c,
      what +
          "\nThe trajectory gets a fresh non-zero id (one above any id the supervisor or "
          "controller\n"
          "has shown) and goes out on pkm/trajectory (reliable, transient-local). pkm prints the\n"
          "supervisor's verdict (SupervisorState accepted_trajectory / rejected_trajectory == "
          "id):\n"
          "exit 0 if accepted, 1 with the supervisor's reason if rejected. If a controller is\n"
          "matched by then, pkm also waits until it reports the trajectory in ControllerStatus.\n");
  cmdline::flag(c, "wait",
                "first wait for the controller (its ControllerStatus writer), then until the "
                "trajectory has finished (the controller moves on, or --duration of gateway time "
                "has passed) and print the tracking error (RMS and max of |(error_x, error_y)| "
                "over its ControllerStatus samples)");
  cmdline::value(c, "timeout", "S",
                 "seconds to wait for the supervisor, its verdict and the controller (--wait "
                 "allows 3 x duration + S of wall time on top)")
      ->default_str("5");
  declareJson(c, "machine-readable result");
  declareDdsOptions(c);
}

}  // namespace

void declareMove(CLI::App& c) {
  cmdline::value(c, "x", "X", "the end point's x [m]")->required();
  cmdline::value(c, "y", "Y", "the end point's y [m]")->required();
  cmdline::value(c, "duration", "T", "the move's duration [s]")->default_str("2");
  declareTrajectory(c, "Point-to-point move of the end effector to (X, Y) [m] in T seconds.\n");
}

void declareCircle(CLI::App& c) {
  cmdline::value(c, "center", "X,Y", "the centre [m]")->required();
  cmdline::value(c, "radius", "R", "the radius [m]")->required();
  cmdline::value(c, "frequency", "F", "revolutions per second")->required();
  cmdline::value(c, "duration", "T",
                 "how long [s]; 0: until another trajectory replaces it (--wait needs T > 0)")
      ->default_str("0");
  declareTrajectory(c,
                    "Circle of radius R [m] about (X, Y) [m] at F revolutions per second, for T "
                    "seconds.\n");
}

namespace {

// Waits until the monitor's ControllerStatus reader has had a sample (a controller is there
// and sends to this reader: a matched writer sends nothing until it has discovered the reader
// too); throws naming the topic after `timeout`.
void waitForControllerStatus(const TopicMonitor& monitor, const dds::Participant& participant,
                             std::chrono::milliseconds timeout, const std::string& shown) {
  if (monitor.waitForSamples({"controller_status"}, timeout)) return;
  const std::string what = monitor.stats("controller_status").writers < 1
                               ? std::string("no writer of ") + dds::kControllerStatusTopic +
                                     " matched within " + shown + " s"
                               : std::string("its ") + dds::kControllerStatusTopic +
                                     " writer matched but sent nothing within " + shown + " s";
  throw std::runtime_error("no controller on DDS domain " + std::to_string(participant.domain()) +
                           ": " + what + " (--wait follows the controller)");
}

int runTrajectory(const Args& args, msg::Trajectory traj) {
  const auto timeout = secondsOption(args, "timeout", 5.0);
  const bool wait = args.has("wait");
  if (wait && !(traj.duration() > 0.0)) throw UsageError("--wait needs a --duration above 0");
  const bool json = args.has("json");

  dds::Participant participant(participantOptions(args, "pkm-commander"));
  TrackingRecorder recorder;
  TopicMonitor monitor(participant);
  monitor.add<msg::ControllerStatus>(
      "controller_status", dds::kControllerStatusTopic, "monitor_reader",
      [&recorder](const msg::ControllerStatus& s) { recorder.onStatus(s); });
  monitor.add<msg::SupervisorState>("supervisor_state", dds::kSupervisorStateTopic,
                                    "supervisor_state_reader");
  Commander commander(participant, timeout);
  if (wait) {
    // --wait follows the controller's ControllerStatus, so the controller must be sending to
    // this reader before the trajectory goes out: this participant is new, and the supervisor's
    // state (which Commander waits for) can arrive before the controller's writer has matched.
    // Deciding "no controller" from the matched count at the verdict lost the first circle
    // after start-up in 1 of 3 tries.
    waitForControllerStatus(monitor, participant, timeout, args.get("timeout", "5"));
  } else {
    // Without --wait a controller is not required, but one that is there must get the
    // trajectory: give its participant a second to be discovered.
    const auto until = std::chrono::steady_clock::now() +
                       std::min<std::chrono::milliseconds>(timeout, std::chrono::seconds(1));
    while (monitor.stats("controller_status").writers < 1 &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // discovery has no event here
    }
  }
  const auto cs = monitor.latest<msg::ControllerStatus>("controller_status");
  traj.id(commander.freshTrajectoryId(cs ? cs->trajectory_id() : 0));
  recorder.follow(traj.id());  // before the verdict: the controller starts on acceptance
  const Verdict v = commander.submit(traj, monitor.stats("controller_status").writers > 0 ? 2 : 1);
  Json out = {{"id", v.id},
              {"accepted", v.accepted},
              {"trajectory", toJson(traj)},
              {"supervisor", toJson(v.state)}};
  if (!v.accepted) {
    if (json)
      std::cout << out.dump(2) << "\n";
    else
      std::printf("trajectory %u rejected: %s\n", v.id, v.reason.c_str());
    throw std::runtime_error("trajectory " + std::to_string(v.id) + " rejected by the supervisor" +
                             (v.reason.empty() ? std::string() : ": " + v.reason));
  }
  if (!json) {
    std::printf("trajectory %u accepted (%s)\n", v.id, trajectoryKindName(traj.kind()));
    std::fflush(stdout);
  }
  bool controller_started = false;
  if (monitor.stats("controller_status").writers > 0) {
    controller_started = recorder.waitStarted(timeout);
    if (!controller_started) {
      std::cerr << "pkm: warning: the controller has not reported trajectory " << v.id << " within "
                << args.get("timeout", "5") << " s\n";
    } else if (!json) {
      std::printf("controller running trajectory %u\n", v.id);
    }
  }
  out["controller_started"] = controller_started;
  if (wait) {
    if (!controller_started) {
      throw std::runtime_error("cannot follow trajectory " + std::to_string(v.id) +
                               ": no controller reports it in " + dds::kControllerStatusTopic);
    }
    const auto budget =
        timeout + std::chrono::milliseconds(static_cast<long long>(3000.0 * traj.duration()));
    const auto end =
        recorder.waitFinished(traj.duration(), budget, [&monitor]() -> std::optional<std::string> {
          const auto s = monitor.latest<msg::SupervisorState>("supervisor_state");
          if (s && (s->mode() == msg::MODE_HOLD || s->mode() == msg::MODE_ESTOP ||
                    s->mode() == msg::MODE_FAULT)) {
            return std::string("supervisor mode ") + modeName(s->mode()) +
                   (s->reason().size() > 0 ? ": " + s->reason().to_string() : std::string());
          }
          return std::nullopt;
        });
    const TrackingSummary t = recorder.summary();
    out["finished"] = end && end->completed;
    out["end"] = end ? end->how : std::string("timeout");
    out["tracking"] = {{"samples", t.samples},
                       {"rms_error", t.rms_error},
                       {"max_error", t.max_error},
                       {"controller_rms_error", t.controller_rms_error},
                       {"controller_max_error", t.controller_max_error},
                       {"saturated_cycles", t.saturated_cycles},
                       {"duration_s", t.duration_s}};
    if (json) {
      std::cout << out.dump(2) << "\n";
    } else {
      std::printf(
          "trajectory %u %s (%s): %zu samples over %.2f s, tracking error RMS %.3f mm, "
          "max %.3f mm (controller: RMS %.3f mm, max %.3f mm), %llu saturated cycles\n",
          v.id, end && end->completed ? "finished" : "interrupted",
          end ? end->how.c_str() : "timeout", t.samples, t.duration_s, t.rms_error * 1e3,
          t.max_error * 1e3, t.controller_rms_error * 1e3, t.controller_max_error * 1e3,
          static_cast<unsigned long long>(t.saturated_cycles));
    }
    if (!end)
      throw std::runtime_error("trajectory " + std::to_string(v.id) + " did not finish in time");
    if (!end->completed) {
      throw std::runtime_error("trajectory " + std::to_string(v.id) + " interrupted: " + end->how);
    }
    return 0;
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}

double positive(const Args& args, const std::string& key) {
  const double v = args.number(key);
  if (!(v > 0.0)) throw UsageError("--" + key + " must be positive");
  return v;
}

}  // namespace

int runMove(const Args& args) {
  msg::Trajectory t;
  t.kind(msg::TRAJECTORY_POINT_TO_POINT);
  t.center_x(args.number("x"));
  t.center_y(args.number("y"));
  t.duration(args.has("duration") ? positive(args, "duration") : 2.0);
  return runTrajectory(args, t);
}

int runCircle(const Args& args) {
  const std::vector<double> c = args.numbers("center");
  if (c.size() != 2) throw UsageError("--center needs X,Y");
  msg::Trajectory t;
  t.kind(msg::TRAJECTORY_CIRCLE);
  t.center_x(c[0]);
  t.center_y(c[1]);
  t.radius(positive(args, "radius"));
  t.frequency(positive(args, "frequency"));
  const double d = args.number("duration", 0.0);
  if (d < 0.0) throw UsageError("--duration must not be negative");
  t.duration(d);
  return runTrajectory(args, t);
}

}  // namespace pkm::cli
