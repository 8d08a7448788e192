// pkm track: closed-loop trajectory tracking against the simulated plant in one process (no
// DDS): every 1 ms the encoders are read, the G~ forward map updates the estimate, the
// controller computes the torques and the plant holds them for the next period. The paper's
// Fig. 11 (kinematic vs dynamic control) is `pkm track --compare --plot fig11.png`.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "pkm/control/closed_loop.hpp"
#include "pkm/control/controller_config_loader.hpp"
#include "pkm/control/stiffness_bandwidth.hpp"
#include "pkm/control/trajectory.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/plot/figure.hpp"

namespace pkm::cli {

void declareTrack(CLI::App& c) {
  cmdline::setProse(
      c,
      "Closed-loop tracking against the simulated plant (libs/sim: constrained dynamics, drive\n"
      "friction and torque limits, quantised encoders), in one process. Each period of the\n"
      "config's controller section (default 1 ms): read the encoders, G~ forward kinematics\n"
      "from the last estimate, the controller, the torque distribution (preload, limits); the\n"
      "torque is applied --latency periods later (default 1, as in the DDS stack) and held.\n"
      "Gains come from the config's controller: section (defaults when absent).\n");
  declareConfig(c);
  cmdline::value(c, "controller", "KIND[,...]",
                 "kinematic (paper §4.1, minimal-norm joint displacement), pd (Fig. 9, per-joint "
                 "PD to IK references), computed-torque (eq. 15-16); a comma list runs each")
      ->default_str("computed-torque");
  cmdline::flag(c, "compare", "the paper's Fig. 11: kinematic and computed-torque");
  cmdline::value(c, "trajectory", "circle|move|hold",
                 "circle: --center, --radius, --frequency, ramped in and out over --ramp; "
                 "move: minimum-jerk --from --to in --move-time; hold: at --from")
      ->default_str("circle");
  cmdline::value(c, "center", "X,Y", "the circle's centre [m]")->default_str("0.30,0.0");
  cmdline::value(c, "radius", "R", "the circle's radius [m]")->default_str("0.08");
  cmdline::value(c, "frequency", "F", "the circle's frequency [Hz]")->default_str("1");
  cmdline::value(c, "ramp", "S", "the circle's ramp in and out [s]")->default_str("0.5");
  cmdline::value(c, "from", "X,Y", "the move's start, the hold's point [m]")
      ->default_str("centre + (radius, 0)");
  cmdline::value(c, "to", "X,Y", "the move's end [m]");
  cmdline::value(c, "move-time", "S", "the move's duration [s]")->default_str("1");
  cmdline::value(c, "duration", "T", "simulated time [s] (the circle ramps out at its end)")
      ->default_str("5");
  cmdline::value(c, "latency", "N", "periods from a measurement to its torque, 0..10")
      ->default_str("1");
  cmdline::value(c, "noise", "RAD",
                 "Gaussian encoder noise before quantisation, seeded by "
                 "--seed")
      ->default_str("0");
  cmdline::value(c, "seed", "S", "the noise's seed")->default_str("1");
  cmdline::flag(c, "no-quantise", "ideal encoders");
  cmdline::value(c, "plant", "model|mujoco",
                 "model: the project's model of the mechanism; mujoco: MuJoCo built from the "
                 "same config (an independent plant)")
      ->default_str("model");
  declareJson(c,
              "{\"rms_error\", \"max_error\" (m), \"peak_torque\" (N m per drive), ...}; "
              "with several controllers {\"runs\": [...]}");
  cmdline::value(c, "plot", "FILE",
                 "PNG of the tracking error |X_d - X| over time, one trace "
                 "per controller");
  cmdline::value(c, "csv", "FILE",
                 "the traces: controller,t,x_d,y_d,x,y,error,tau1..tau_nu,"
                 "status");
}

namespace {

Eigen::Vector2d point(const Args& args, const std::string& key, const Eigen::Vector2d& fallback) {
  if (!args.has(key)) return fallback;
  const std::vector<double> v = args.numbers(key);
  if (v.size() != 2) throw UsageError("--" + key + " needs two values X,Y");
  return {v[0], v[1]};
}

struct Setup {
  ctl::Trajectory trajectory = ctl::HoldTrajectory(Eigen::Vector2d::Zero());
  std::string description;
  nlohmann::json json;
};

Setup trajectoryFrom(const Args& args, double duration) {
  const std::string kind = args.get("trajectory", "circle");
  const Eigen::Vector2d centre = point(args, "center", {0.30, 0.0});
  const double radius = args.number("radius", 0.08);
  char buf[256];
  try {
    if (kind == "circle") {
      ctl::CircleTrajectory::Params p;
      p.centre = centre;
      p.radius = radius;
      p.frequency = args.number("frequency", 1.0);
      p.ramp_time = args.number("ramp", 0.5);
      p.duration = duration;
      std::snprintf(buf, sizeof buf, "circle r = %.3f m about (%.3f, %.3f) m at %.2f Hz", radius,
                    centre.x(), centre.y(), p.frequency);
      return {ctl::CircleTrajectory(p),
              buf,
              {{"kind", "circle"},
               {"center", {centre.x(), centre.y()}},
               {"radius", radius},
               {"frequency", p.frequency},
               {"ramp", p.ramp_time},
               {"duration", duration}}};
    }
    const Eigen::Vector2d from = point(args, "from", centre + Eigen::Vector2d(radius, 0.0));
    if (kind == "move") {
      const Eigen::Vector2d to = point(args, "to", centre);
      const double T = args.number("move-time", 1.0);
      std::snprintf(buf, sizeof buf, "move (%.3f, %.3f) -> (%.3f, %.3f) m in %.2f s", from.x(),
                    from.y(), to.x(), to.y(), T);
      return {ctl::PointToPointTrajectory(from, to, T),
              buf,
              {{"kind", "move"},
               {"from", {from.x(), from.y()}},
               {"to", {to.x(), to.y()}},
               {"move_time", T}}};
    }
    if (kind == "hold") {
      std::snprintf(buf, sizeof buf, "hold at (%.3f, %.3f) m", from.x(), from.y());
      return {ctl::HoldTrajectory(from), buf, {{"kind", "hold"}, {"at", {from.x(), from.y()}}}};
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  throw UsageError("unknown --trajectory '" + kind + "' (expected circle, move or hold)");
}

nlohmann::json runJson(const ctl::ClosedLoopResult& r) {
  nlohmann::json counts = nlohmann::json::object();
  for (std::size_t s = 0; s < r.status_counts.size(); ++s) {
    if (r.status_counts[s] > 0)
      counts[ctl::toString(static_cast<ctl::Status>(s))] = r.status_counts[s];
  }
  return {{"controller", ctl::toString(r.kind)},
          {"rms_error", r.rms_error},
          {"max_error", r.max_error},
          {"peak_torque", r.peak_torque},
          {"cycles", r.cycles},
          {"status_counts", counts},
          {"plant_status", kin::toString(r.plant_status)}};
}

void writeCsv(const std::string& path, const std::vector<ctl::ClosedLoopResult>& runs, int nu) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the CSV file");
  out << "controller,t,x_d,y_d,x,y,error";
  for (int i = 0; i < nu; ++i) out << ",tau" << i + 1;
  out << ",status\n";
  char buf[64];
  for (const auto& r : runs) {
    for (const auto& c : r.trace) {
      out << ctl::toString(r.kind);
      for (double v : {c.t, c.X_d.x(), c.X_d.y(), c.X.x(), c.X.y(), c.error}) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        out << buf;
      }
      for (int i = 0; i < nu; ++i) {
        std::snprintf(buf, sizeof buf, ",%.6g", c.tau[static_cast<std::size_t>(i)]);
        out << buf;
      }
      out << "," << ctl::toString(c.status) << "\n";
    }
  }
}

void writePlot(const std::string& path, const std::vector<ctl::ClosedLoopResult>& runs,
               const std::string& description) {
  plot::Figure fig(1100, 520);
  plot::Axes& ax = fig.axes();
  std::string title = "Tracking error, " + description;
  ax.title(title).xlabel("time (s)").ylabel("|X_d - X| (mm)").legend(plot::Corner::kTopLeft);
  double t_end = 0.0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    std::vector<double> t, e;
    t.reserve(r.trace.size());
    e.reserve(r.trace.size());
    for (const auto& c : r.trace) {
      t.push_back(c.t);
      e.push_back(c.error * 1e3);
    }
    if (!t.empty()) t_end = std::max(t_end, t.back());
    char label[160];
    std::snprintf(label, sizeof label, "%s (RMS %.3f mm, max %.3f mm)", ctl::toString(r.kind),
                  r.rms_error * 1e3, r.max_error * 1e3);
    plot::LineStyle style;
    style.color = plot::categorical(static_cast<int>(k));
    style.width = 1.5;
    style.label = label;
    ax.line(std::move(t), std::move(e), style);
  }
  ax.xlim(0.0, t_end);
  fig.savePng(path);
}

}  // namespace

int runTrack(const Args& args) {
  const model::Mechanism m = loadConfig(args);
  const ctl::ControllerConfig cfg = ctl::loadControllerConfig(args.get("config"), m);

  std::vector<ctl::ControllerKind> kinds;
  if (args.has("compare") && args.has("controller")) {
    throw UsageError("--compare and --controller exclude each other");
  }
  const std::string list =
      args.has("compare") ? "kinematic,computed-torque" : args.get("controller", "computed-torque");
  for (const auto& name : splitComma(list)) {
    try {
      kinds.push_back(ctl::parseControllerKind(name));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  if (kinds.empty()) throw UsageError("--controller is empty");

  ctl::ClosedLoopOptions opt;
  opt.duration = args.number("duration", 5.0);
  if (!(opt.duration > 0.0) || opt.duration > 3600.0) {
    throw UsageError("--duration must be in (0, 3600] s");
  }
  const double latency = args.number("latency", 1.0);
  if (latency < 0.0 || latency > 10.0 || latency != std::floor(latency)) {
    throw UsageError("--latency must be a whole number of periods in 0..10");
  }
  opt.latency_cycles = static_cast<int>(latency);
  opt.encoder_noise = args.number("noise", 0.0);
  if (opt.encoder_noise < 0.0) throw UsageError("--noise must not be negative");
  const double seed = args.number("seed", 1.0);
  if (seed < 0.0 || seed != std::floor(seed) || seed > 1e15) {
    throw UsageError("--seed must be a non-negative integer");
  }
  opt.seed = static_cast<std::uint64_t>(seed);
  opt.quantise = !args.has("no-quantise");
  opt.record_trace = args.has("plot") || args.has("csv");
  try {
    opt.plant = sim::parsePlantKind(args.get("plant", "model"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--plant: ") + e.what());
  }

  const Setup setup = trajectoryFrom(args, opt.duration);
  std::vector<ctl::ClosedLoopResult> runs;
  for (const ctl::ControllerKind kind : kinds) {
    try {
      runs.push_back(ctl::runClosedLoop(m, kind, cfg, setup.trajectory, opt));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  }
  const int nu = static_cast<int>(m.actuated.size());
  if (args.has("csv")) writeCsv(args.get("csv"), runs, nu);
  if (args.has("plot")) writePlot(args.get("plot"), runs, setup.description);
  bool plant_ok = true;
  for (const auto& r : runs) plant_ok = plant_ok && r.plant_status == kin::Status::kOk;

  if (args.has("json")) {
    nlohmann::json out;
    if (runs.size() == 1) {
      out = runJson(runs.front());
    } else {
      out["runs"] = nlohmann::json::array();
      for (const auto& r : runs) out["runs"].push_back(runJson(r));
    }
    out["trajectory"] = setup.json;
    out["seed"] = opt.seed;
    out["period"] = cfg.period;
    out["latency_cycles"] = opt.latency_cycles;
    out["plant"] = sim::toString(opt.plant);
    out["model_scale"] = {{"mass", cfg.model_scale.mass}, {"inertia", cfg.model_scale.inertia}};
    printJson(out);
    return plant_ok ? 0 : 1;
  }

  std::printf("%s, %.2f s, period %.4g s, latency %d cycle(s), %s encoders (seed %llu), %s plant\n",
              setup.description.c_str(), opt.duration, cfg.period, opt.latency_cycles,
              opt.quantise ? "quantised" : "ideal", static_cast<unsigned long long>(opt.seed),
              sim::toString(opt.plant));
  if (cfg.model_scale.mass != 1.0 || cfg.model_scale.inertia != 1.0) {
    std::printf("  the computed-torque model's masses x %.3g, inertias x %.3g (model_scale)\n",
                cfg.model_scale.mass, cfg.model_scale.inertia);
  }
  // Bandwidth class of each controller at the start point.
  const dyn::InertialModel model = dyn::InertialModel::fromMechanism(m);
  const Eigen::Vector2d X0 = setup.trajectory.sample(0.0).p;
  for (const ctl::ControllerKind kind : kinds) {
    if (kind == ctl::ControllerKind::kComputedTorque) {
      const double w = std::sqrt(cfg.computed_torque.kp);
      std::printf("  computed-torque: K_p = %.4g, K_d = %.4g: omega = %.1f rad/s, zeta = %.2f\n",
                  cfg.computed_torque.kp, cfg.computed_torque.kd, w,
                  cfg.computed_torque.kd / (2 * w));
    } else {
      const double k = kind == ctl::ControllerKind::kKinematic ? cfg.kinematic.k : cfg.pd.kp;
      const double kd = kind == ctl::ControllerKind::kKinematic ? cfg.kinematic.kd : cfg.pd.kd;
      const ctl::StiffnessModes modes = ctl::stiffnessModes(model, X0, k);
      const Eigen::Vector2d zeta = ctl::stiffnessDampingRatios(modes, k, kd);
      std::printf(
          "  %s: k = %.4g N m/rad, k_d = %.4g N m s/rad: Cartesian modes %.1f, %.1f "
          "rad/s (zeta %.2f, %.2f) at the start point\n",
          ctl::toString(kind), k, kd, modes.omega(0), modes.omega(1), zeta(0), zeta(1));
    }
  }
  std::printf("%-16s %12s %12s   %s\n", "controller", "rms error", "max error",
              "peak torque (N m)");
  for (const auto& r : runs) {
    std::printf("%-16s %9.4f mm %9.4f mm  ", ctl::toString(r.kind), r.rms_error * 1e3,
                r.max_error * 1e3);
    for (double p : r.peak_torque) std::printf(" %6.3f", p);
    const long limited = r.status_counts[static_cast<int>(ctl::Status::kRedistributed)] +
                         r.status_counts[static_cast<int>(ctl::Status::kSaturated)];
    if (limited > 0) {
      std::printf("   (limits active in %ld cycles, saturated in %ld)", limited,
                  r.status_counts[static_cast<int>(ctl::Status::kSaturated)]);
    }
    const long failed = r.cycles - r.status_counts[static_cast<int>(ctl::Status::kOk)] - limited;
    if (failed > 0) std::printf("   (no torque in %ld cycles)", failed);
    if (r.plant_status != kin::Status::kOk) {
      std::printf("   plant stopped after %ld cycles: %s", r.cycles, kin::toString(r.plant_status));
    }
    std::printf("\n");
  }
  if (args.has("plot")) std::printf("plot: %s\n", args.get("plot").c_str());
  if (args.has("csv")) std::printf("csv: %s\n", args.get("csv").c_str());
  return plant_ok ? 0 : 1;
}

}  // namespace pkm::cli
