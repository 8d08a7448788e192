#include "launch_demo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "dds_commander.hpp"
#include "dds_message_json.hpp"
#include "dds_topic_monitor.hpp"
#include "dds_topic_table.hpp"
#include "dds_tracking_recorder.hpp"
#include "pkm/dds/convert.hpp"
#include "stack_client_names.hpp"
#include "trajectory_request.hpp"

#ifdef PKM_HAVE_PLOT
#include "pkm/plot/figure.hpp"
#endif

namespace pkm::cli {

namespace {

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

struct EeSample {
  std::int64_t time_ns;
  double x, y, sigma_min, residual;
  bool valid;
};

/// ee_state samples, recorded only while the trajectory runs.
struct EeRecorder {
  std::mutex mutex;
  bool on = false;
  std::vector<EeSample> samples;
  void onSample(const msg::EndEffectorState& s) {
    std::lock_guard lock(mutex);
    if (on) {
      samples.push_back(
          {s.stamp().time_ns(), s.x(), s.y(), s.sigma_min(), s.residual(), s.valid()});
    }
  }
};

const char* const kCyclic[] = {"joint_state", "ee_state", "drive_command"};

// The plan the controller runs is an approach from where the end-effector stands to the
// circle's start, then the circle (libs/stack/trajectory_request.hpp). The same rule gives
// the approach's duration here, from the first ee_state of the run (recorded from the
// controller's first status of the trajectory on, when the approach has barely begun).
// 0: no approach (already at the start) or no ee_state.
double approachSeconds(const msg::Trajectory& traj, const std::vector<EeSample>& ee) {
  for (const auto& s : ee) {
    if (!s.valid) continue;
    try {
      const svc::TrajectoryPlan plan =
          svc::makePlan(dds::trajectoryRequest(traj), Eigen::Vector2d(s.x, s.y));
      return plan.approach ? plan.approach_time : 0.0;
    } catch (const std::invalid_argument&) {
      return 0.0;
    }
  }
  return 0.0;
}

#ifdef PKM_HAVE_PLOT
// Splits a series at time `split` (s): the samples before it and the ones from it on, the
// boundary sample in both so that the two lines join; NaN elsewhere (a break in the line).
void splitAt(const std::vector<double>& t, const std::vector<double>& v, double split,
             std::vector<double>& before, std::vector<double>& after) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  before.assign(v.size(), nan);
  after.assign(v.size(), nan);
  bool joined = false;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (t[i] < split) {
      before[i] = v[i];
    } else {
      after[i] = v[i];
      if (!joined) before[i] = v[i];
      joined = true;
    }
  }
}

void writePlot(const std::string& path, const std::vector<TrackingSample>& ts,
               const std::vector<EeSample>& ee, const DemoOptions& o, double rms,
               double approach_s) {
  plot::Figure fig(1000, 900, 2, 1);
  const plot::Color approach_color = plot::categorical(7);  // grey: not the circle
  const std::string approach_label =
      "approach to the circle's start (" + fmt("%.2f", approach_s) + " s)";
  std::vector<double> t, e;
  for (const auto& s : ts) {
    t.push_back(static_cast<double>(s.time_ns - ts.front().time_ns) * 1e-9);
    e.push_back(std::hypot(s.error_x, s.error_y) * 1e3);
  }
  plot::Axes& a = fig.axes(0, 0);
  a.title("tracking error |(error_x, error_y)| (ControllerStatus) of the demo (RMS " +
          fmt("%.3f", rms * 1e3) + " mm)")
      .xlabel("t [s] (gateway clock, from the controller's start)")
      .ylabel("|e| [mm]")
      .legend(plot::Corner::kTopRight);
  std::vector<double> e_approach, e_circle;
  splitAt(t, e, approach_s, e_approach, e_circle);
  if (approach_s > 0.0) {
    a.line(t, e_approach, {approach_color, 1.5, plot::Dash::kSolid, approach_label});
    const double e_max = *std::max_element(e.begin(), e.end());
    a.line({approach_s, approach_s}, {0.0, e_max}, {plot::kBlack, 1.0, plot::Dash::kDotted, ""});
  }
  a.line(t, e_circle, {plot::categorical(0), 1.5, plot::Dash::kSolid, "circle"});
  plot::Axes& b = fig.axes(1, 0);
  std::vector<double> cx, cy, px, py;
  for (int k = 0; k <= 360; ++k) {
    const double th = 2.0 * std::numbers::pi * k / 360.0;
    cx.push_back(o.center_x + o.radius * std::cos(th));
    cy.push_back(o.center_y + o.radius * std::sin(th));
  }
  std::vector<double> pt;  // s, on the time axis of the tracking error
  for (const auto& s : ee) {
    pt.push_back(static_cast<double>(s.time_ns - ts.front().time_ns) * 1e-9);
    px.push_back(s.valid ? s.x : std::numeric_limits<double>::quiet_NaN());
    py.push_back(s.valid ? s.y : std::numeric_limits<double>::quiet_NaN());
  }
  b.title("end-effector path (ee_state): the approach from where it stood, then the circle")
      .xlabel("x [m]")
      .ylabel("y [m]")
      .equalAspect()
      .legend(plot::Corner::kTopRight);
  b.line(cx, cy, {plot::kBlack, 1.0, plot::Dash::kDashed, "reference circle"});
  std::vector<double> ax, ay, qx, qy;
  splitAt(pt, px, approach_s, ax, qx);
  splitAt(pt, py, approach_s, ay, qy);
  if (approach_s > 0.0) {
    b.line(ax, ay, {approach_color, 1.5, plot::Dash::kSolid, "ee_state, " + approach_label});
    for (std::size_t i = 0; i < ax.size(); ++i) {
      if (std::isfinite(ax[i])) {
        b.markers({ax[i]}, {ay[i]},
                  {approach_color, plot::Marker::kCircle, 7.0, true, plot::kBlack, 1.0,
                   "start of the approach"});
        break;
      }
    }
  }
  b.line(qx, qy, {plot::categorical(1), 1.5, plot::Dash::kSolid, "ee_state, circle"});
  fig.savePng(path);
}
#endif

}  // namespace

void writeDemoFailure(const DemoOptions& o, const std::string& failure, const DemoLog& log) {
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  const Json report = {{"demo", "circle"},
                       {"lockstep", o.lockstep},
                       {"passed", false},
                       {"accepted", nullptr},
                       {"failures", {failure}}};
  std::ofstream(std::filesystem::path(o.out_dir) / "report.json") << report.dump(2) << "\n";
  log("demo FAILED: " + failure, true);
  log("demo report written to " + o.out_dir + "/report.json", false);
}

int runDemo(dds::Participant& participant, const DemoOptions& o, const DemoLog& log,
            const std::atomic<bool>& stop) {
  namespace fs = std::filesystem;
  TrackingRecorder recorder;
  EeRecorder ee;
  TopicMonitor mon(participant);
  mon.add<msg::ControllerStatus>(
      "controller_status", dds::kControllerStatusTopic, "monitor_reader",
      [&recorder](const msg::ControllerStatus& s) { recorder.onStatus(s); });
  mon.add<msg::DriveStatus>("drive_status", dds::kDriveStatusTopic, "drive_status_reader");
  mon.add<msg::SupervisorState>("supervisor_state", dds::kSupervisorStateTopic,
                                "supervisor_state_reader");
  // The cyclic topics with their own reader profiles: their deadline counters.
  mon.add<msg::JointState>("joint_state", dds::kJointStateTopic,
                           findTopic("joint_state").profile("reader", o.lockstep));
  mon.add<msg::EndEffectorState>("ee_state", dds::kEeStateTopic,
                                 findTopic("ee_state").profile("reader", o.lockstep),
                                 [&ee](const msg::EndEffectorState& s) { ee.onSample(s); });
  mon.add<msg::DriveCommand>("drive_command", dds::kDriveCommandTopic,
                             findTopic("drive_command").profile("reader", o.lockstep));

  Commander commander(participant, o.timeout);
  commander.setStop(&stop);
  Json report = {{"demo", "circle"}, {"lockstep", o.lockstep}, {"domain", participant.domain()}};
  std::vector<std::string> failures;
  msg::Trajectory traj;
  traj.kind(msg::TRAJECTORY_CIRCLE);
  traj.center_x(o.center_x);
  traj.center_y(o.center_y);
  traj.radius(o.radius);
  traj.frequency(o.frequency);
  traj.duration(o.duration);
  std::optional<TrajectoryEnd> end;
  std::uint64_t late_before = 0;
  std::map<std::string, std::uint64_t> deadline_before;
  try {
    // Wait for the supervisor to leave INIT, then enable.
    const auto ready = commander.waitForState(
        [](const msg::SupervisorState& s) { return s.mode() != msg::MODE_INIT; });
    if (!ready) throw std::runtime_error("the supervisor did not leave INIT");
    // The report is made of what these readers receive: a writer sends to a reader only
    // once it has discovered it, which can take a discovery round trip after the stack is up.
    const std::vector<std::string> recorded = {"joint_state", "ee_state", "controller_status",
                                               "drive_status"};
    if (!mon.waitForSamples(recorded, o.timeout, &stop)) {
      if (stop) throw std::runtime_error("stopped");
      std::string silent;
      for (const auto& k : recorded) {
        if (mon.stats(k).samples == 0) silent += (silent.empty() ? "" : ", ") + k;
      }
      throw std::runtime_error("no " + silent + " sample reached pkm within " +
                               fmt("%.3g", o.timeout.count() * 1e-3) + " s of the stack being up");
    }
    log(std::string("demo: supervisor mode ") + modeName(ready->mode()) + ", enabling", false);
    const OperatorResult en = commander.operate(msg::OPERATOR_ENABLE);
    log(std::string("demo: enabled, mode ") + modeName(en.state.mode()), false);

    const auto cs = mon.latest<msg::ControllerStatus>("controller_status");
    traj.id(commander.freshTrajectoryId(cs ? cs->trajectory_id() : 0));
    recorder.follow(traj.id());
    if (const auto d = mon.latest<msg::DriveStatus>("drive_status")) late_before = d->late_cycles();
    for (const char* k : kCyclic) deadline_before[k] = mon.stats(k).deadline_missed;
    const Verdict v = commander.submit(traj, mon.stats("controller_status").writers > 0 ? 2 : 1);
    report["trajectory"] = toJson(traj);
    report["accepted"] = v.accepted;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "demo: circle centre (%.3f, %.3f) m, radius %.3f m, %.3g Hz, %.3g s: "
                  "trajectory %u %s",
                  o.center_x, o.center_y, o.radius, o.frequency, o.duration, v.id,
                  v.accepted ? "accepted" : ("rejected: " + v.reason).c_str());
    log(buf, !v.accepted);
    if (!v.accepted)
      throw std::runtime_error("the supervisor rejected the demo circle: " + v.reason);
    if (!recorder.waitStarted(o.timeout)) {
      throw std::runtime_error("the controller did not start trajectory " + std::to_string(v.id));
    }
    {
      std::lock_guard lock(ee.mutex);
      ee.on = true;
    }
    // Lock-step may run slower than real time: allow 10 x the duration of wall time.
    const auto budget =
        o.timeout + std::chrono::milliseconds(static_cast<long long>(10000.0 * o.duration));
    end = recorder.waitFinished(o.duration, budget, [&]() -> std::optional<std::string> {
      if (stop) return std::string("stopped");
      const auto s = mon.latest<msg::SupervisorState>("supervisor_state");
      if (s && (s->mode() == msg::MODE_HOLD || s->mode() == msg::MODE_ESTOP ||
                s->mode() == msg::MODE_FAULT)) {
        return std::string("supervisor mode ") + modeName(s->mode()) + ": " +
               s->reason().to_string();
      }
      return std::nullopt;
    });
    if (!end)
      failures.push_back("the trajectory did not finish in time");
    else if (!end->completed)
      failures.push_back("the trajectory was interrupted: " + end->how);
  } catch (const std::exception& e) {
    failures.push_back(e.what());
  }
  {
    std::lock_guard lock(ee.mutex);
    ee.on = false;
  }
  mon.stop();

  // Figures.
  const TrackingSummary t = recorder.summary();
  const std::vector<TrackingSample> ts = recorder.samples();
  report["end"] = end ? end->how : std::string("not finished");
  report["tracking"] = {{"samples", t.samples},
                        {"rms_error_m", t.rms_error},
                        {"max_error_m", t.max_error},
                        {"controller_rms_error_m", t.controller_rms_error},
                        {"controller_max_error_m", t.controller_max_error},
                        {"saturated_cycles", t.saturated_cycles},
                        {"duration_s", t.duration_s},
                        {"error_bound_m", o.error_bound}};
  const auto ds = mon.latest<msg::DriveStatus>("drive_status");
  if (ds) {
    report["latency"] = {{"scope",
                          "joint_state k published -> drive_command k received, "
                          "over the cycles since the gateway started"},
                         {"cycles", ds->cycles()},
                         {"p50_us", ds->latency_p50_us()},
                         {"p99_us", ds->latency_p99_us()},
                         {"p999_us", ds->latency_p999_us()},
                         {"max_us", ds->latency_max_us()},
                         {"late_cycles", ds->late_cycles()},
                         {"late_cycles_during_run", ds->late_cycles() - late_before},
                         {"watchdog_trips", ds->watchdog_trips()},
                         {"rejected_commands", ds->rejected_commands()}};
  } else {
    report["latency"] = nullptr;
  }
  Json misses = Json::object();
  for (const char* k : kCyclic) {
    const auto before = deadline_before.contains(k) ? deadline_before[k] : 0;
    misses[k] = mon.stats(k).deadline_missed - before;
  }
  report["deadline_misses_during_run"] = misses;
  report["deadline_note"] = o.lockstep ? "lock-step profiles have no deadline"
                                       : "requested-deadline misses of this monitor's readers";
  std::vector<EeSample> ees;
  {
    std::lock_guard lock(ee.mutex);
    ees = ee.samples;
  }
  double sigma_lo = std::numeric_limits<double>::infinity(), residual_hi = 0.0;
  for (const auto& s : ees) {
    if (!s.valid) continue;
    sigma_lo = std::min(sigma_lo, s.sigma_min);
    residual_hi = std::max(residual_hi, s.residual);
  }
  // The approach segment's duration, s from the first tracking sample (0: none).
  const double approach_s = approachSeconds(traj, ees);
  report["tracking"]["approach_s"] = approach_s;
  report["ee_state"] = {{"samples", ees.size()},
                        {"sigma_min_min", std::isfinite(sigma_lo) ? Json(sigma_lo) : Json(nullptr)},
                        {"residual_max", residual_hi}};

  if (failures.empty()) {
    if (t.samples == 0) failures.push_back("no ControllerStatus samples of the trajectory");
    if (!ds) failures.push_back("no DriveStatus from the gateway");
    if (ees.empty()) failures.push_back("no ee_state samples during the trajectory");
    if (t.samples > 0 && !(t.rms_error <= o.error_bound)) {
      failures.push_back("RMS tracking error " + fmt("%.3g", t.rms_error * 1e3) +
                         " mm is above the bound " + fmt("%.3g", o.error_bound * 1e3) + " mm");
    }
  }
  report["passed"] = failures.empty();
  report["failures"] = failures;

  // Files.
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    log("demo: cannot create " + o.out_dir + ": " + ec.message(), true);
    return 1;
  }
  const fs::path dir(o.out_dir);
  {
    std::ofstream csv(dir / "tracking_error.csv");
    csv << "t_s,error_x_m,error_y_m,error_m\n";
    for (const auto& s : ts) {
      csv << static_cast<double>(s.time_ns - ts.front().time_ns) * 1e-9 << "," << s.error_x << ","
          << s.error_y << "," << std::hypot(s.error_x, s.error_y) << "\n";
    }
  }
  {
    std::ofstream csv(dir / "ee_state.csv");
    csv << "t_s,x_m,y_m,sigma_min,residual,valid\n";
    for (const auto& s : ees) {
      csv << static_cast<double>(s.time_ns - ees.front().time_ns) * 1e-9 << "," << s.x << "," << s.y
          << "," << s.sigma_min << "," << s.residual << "," << (s.valid ? 1 : 0) << "\n";
    }
  }
  Json files = {{"tracking_csv", "tracking_error.csv"}, {"ee_csv", "ee_state.csv"}};
#ifdef PKM_HAVE_PLOT
  if (!ts.empty()) {
    try {
      writePlot((dir / "tracking_error.png").string(), ts, ees, o, t.rms_error, approach_s);
      files["plot"] = "tracking_error.png";
    } catch (const std::exception& e) {
      files["plot"] = nullptr;
      log(std::string("demo: no plot: ") + e.what(), true);
    }
  } else {
    files["plot"] = nullptr;
  }
#else
  files["plot"] = nullptr;
  files["plot_note"] = "pkm was built without libs/plot: CSV only";
  log("demo: pkm was built without libs/plot: no PNG, CSV only", false);
#endif
  report["files"] = files;
  std::ofstream(dir / "report.json") << report.dump(2) << "\n";

  // The report on stdout.
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "demo report: tracking error RMS %.3f mm, max %.3f mm over %zu samples (%.2f s); "
                "controller's own RMS %.3f mm, max %.3f mm; %llu saturated cycles",
                t.rms_error * 1e3, t.max_error * 1e3, t.samples, t.duration_s,
                t.controller_rms_error * 1e3, t.controller_max_error * 1e3,
                static_cast<unsigned long long>(t.saturated_cycles));
  log(buf, false);
  if (ds) {
    std::snprintf(buf, sizeof buf,
                  "demo report: loop latency p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us "
                  "over %llu cycles; late cycles %llu (%llu during the run)",
                  ds->latency_p50_us(), ds->latency_p99_us(), ds->latency_p999_us(),
                  ds->latency_max_us(), static_cast<unsigned long long>(ds->cycles()),
                  static_cast<unsigned long long>(ds->late_cycles()),
                  static_cast<unsigned long long>(ds->late_cycles() - late_before));
    log(buf, false);
  }
  std::snprintf(buf, sizeof buf,
                "demo report: deadline misses during the run: joint_state %llu, ee_state %llu, "
                "drive_command %llu%s",
                misses["joint_state"].get<unsigned long long>(),
                misses["ee_state"].get<unsigned long long>(),
                misses["drive_command"].get<unsigned long long>(),
                o.lockstep ? " (lock-step: no deadlines)" : "");
  log(buf, false);
  log("demo report written to " + dir.string() + "/report.json", false);
  for (const auto& f : failures) log("demo FAILED: " + f, true);
  if (failures.empty()) log("demo passed", false);
  return failures.empty() ? 0 : 1;
}

}  // namespace pkm::cli
