// pkm plot: PNG figures of a pkm recording (MCAP): tracking error, sigma_min, torques, loop
// latency over time, drawn with pkm::plot as the demo's tracking_error.png is.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "cli_common.hpp"
#include "dds_cli_options.hpp"
#include "mcap_recording.hpp"
#include "pkm/dds/raw_endpoint.hpp"
#if PKM_HAVE_PLOT
#include "pkm/plot/figure.hpp"
#endif

namespace pkm::cli {

void declarePlot(CLI::App& c) {
  cmdline::setProse(
      c,
      "Draws a pkm record file (validated as pkm replay does) into DIR (created):\n"
      "  tracking_error.png  |(error_x, error_y)| of controller_status [mm]\n"
      "  sigma_min.png       sigma_min of ee_state and of singularity, with its warn / hold "
      "levels\n"
      "  torques.png         drive_command torque of every joint [N m]\n"
      "  loop_latency.png    per cycle: drive_command k's source timestamp minus joint_state k's\n"
      "                      (gateway publishes -> controller publishes), and the gateway's own\n"
      "                      p50 / p99 from drive_status [us]\n"
      "The time axis is the recorder's receive time (log_time) from the first sample. A figure\n"
      "whose topics are not in the file is skipped (said on stdout); none at all: exit 1.\n");
  cmdline::positional(c, "recording", "RUN.mcap", "the pkm record file");
  cmdline::value(c, "out", "DIR", "where the PNGs go (created)")->required();
}

#if PKM_HAVE_PLOT
namespace {

struct Series {
  std::vector<double> t, v;
};

double seconds(std::uint64_t log_time, std::uint64_t t0) {
  return static_cast<double>(static_cast<long long>(log_time - t0)) * 1e-9;
}

template <class T>
bool decodeAs(const mcap::Message& m, T& out) {
  return dds::decode(m.data.data(), m.data.size(), out);
}

}  // namespace
#endif

int runPlot(const Args& args) {
  if (!args.has("recording")) throw UsageError("give exactly one recording (RUN.mcap)");
  const std::string file = args.get("recording");
#if !PKM_HAVE_PLOT
  throw std::runtime_error("this pkm was built without pkm::plot (cairo)");
#else
  const Recording rec = readRecording(file);
  const std::filesystem::path dir = args.get("out");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  if (rec.file.messages.empty()) throw std::runtime_error(file + ": no samples to plot");
  std::uint64_t t0 = rec.file.messages.front().log_time;
  for (const auto& m : rec.file.messages) t0 = std::min(t0, m.log_time);

  Series err, sigma_ee, sigma_sing, warn, hold, p50, p99, loop;
  std::map<int, Series> torque;
  std::map<std::uint64_t, std::uint64_t> joint_state_pub;                 // cycle -> publish_time
  std::vector<std::pair<std::uint64_t, const mcap::Message*> > commands;  // cycle, message
  for (const auto& m : rec.file.messages) {
    const std::string topic = rec.topicOf(m.channel_id)->short_name;
    const double t = seconds(m.log_time, t0);
    if (topic == "controller_status") {
      msg::ControllerStatus s;
      if (!decodeAs(m, s)) continue;
      err.t.push_back(t);
      err.v.push_back(std::hypot(s.error_x(), s.error_y()) * 1e3);
    } else if (topic == "ee_state") {
      msg::EndEffectorState s;
      if (!decodeAs(m, s)) continue;
      sigma_ee.t.push_back(t);
      sigma_ee.v.push_back(s.valid() ? s.sigma_min() : std::nan(""));
    } else if (topic == "singularity") {
      msg::SingularityStatus s;
      if (!decodeAs(m, s)) continue;
      sigma_sing.t.push_back(t);
      sigma_sing.v.push_back(s.sigma_min());
      warn.t.push_back(t);
      warn.v.push_back(s.sigma_warn());
      hold.t.push_back(t);
      hold.v.push_back(s.sigma_hold());
    } else if (topic == "drive_command") {
      msg::DriveCommand s;
      if (!decodeAs(m, s)) continue;
      for (std::size_t i = 0; i < s.torque().size(); ++i) {
        const int j = i < s.joint().size() ? s.joint()[i] : static_cast<int>(i);
        torque[j].t.push_back(t);
        torque[j].v.push_back(s.torque()[i]);
      }
      commands.emplace_back(s.stamp().cycle(), &m);
    } else if (topic == "joint_state") {
      msg::JointState s;
      if (!decodeAs(m, s)) continue;
      joint_state_pub[s.stamp().cycle()] = m.publish_time;
    } else if (topic == "drive_status") {
      msg::DriveStatus s;
      if (!decodeAs(m, s) || s.cycles() == 0) continue;
      p50.t.push_back(t);
      p50.v.push_back(s.latency_p50_us());
      p99.t.push_back(t);
      p99.v.push_back(s.latency_p99_us());
    }
  }
  for (const auto& [cycle, m] : commands) {
    const auto it = joint_state_pub.find(cycle);
    if (it == joint_state_pub.end()) continue;
    loop.t.push_back(seconds(m->log_time, t0));
    loop.v.push_back(static_cast<double>(static_cast<long long>(m->publish_time - it->second)) *
                     1e-3);
  }

  const std::string x_label = "t [s] (pkm record's receive time, from the first sample)";
  int written = 0;
  auto save = [&](const plot::Figure& fig, const char* name) {
    fig.savePng((dir / name).string());
    std::printf("pkm plot: %s\n", (dir / name).string().c_str());
    ++written;
  };
  auto skip = [](const char* name, const char* why) {
    std::printf("pkm plot: %s skipped (%s)\n", name, why);
  };
  if (!err.t.empty()) {
    plot::Figure fig(1000, 500);
    fig.axes()
        .title("tracking error |(error_x, error_y)| (controller_status)")
        .xlabel(x_label)
        .ylabel("|e| [mm]")
        .line(err.t, err.v, {plot::categorical(0), 1.5, plot::Dash::kSolid, ""});
    save(fig, "tracking_error.png");
  } else {
    skip("tracking_error.png", "no controller_status samples");
  }
  if (!sigma_ee.t.empty() || !sigma_sing.t.empty()) {
    plot::Figure fig(1000, 500);
    plot::Axes& a = fig.axes();
    a.title("sigma_min of the actuation Jacobian G^T")
        .xlabel(x_label)
        .ylabel("sigma_min [rad/m]")
        .legend(plot::Corner::kTopRight);
    if (!sigma_ee.t.empty())
      a.line(sigma_ee.t, sigma_ee.v, {plot::categorical(0), 1.5, plot::Dash::kSolid, "ee_state"});
    if (!sigma_sing.t.empty()) {
      a.line(sigma_sing.t, sigma_sing.v,
             {plot::categorical(1), 1.5, plot::Dash::kDashed, "singularity"});
      a.line(warn.t, warn.v, {plot::categorical(2), 1.0, plot::Dash::kDotted, "sigma_warn"});
      a.line(hold.t, hold.v, {plot::categorical(3), 1.0, plot::Dash::kDotted, "sigma_hold"});
    }
    save(fig, "sigma_min.png");
  } else {
    skip("sigma_min.png", "no ee_state or singularity samples");
  }
  if (!torque.empty()) {
    plot::Figure fig(1000, 500);
    plot::Axes& a = fig.axes();
    a.title("joint torques (drive_command)")
        .xlabel(x_label)
        .ylabel("torque [N m]")
        .legend(plot::Corner::kTopRight);
    int k = 0;
    for (const auto& [j, s] : torque) {
      a.line(s.t, s.v,
             {plot::categorical(k++), 1.2, plot::Dash::kSolid, "joint " + std::to_string(j)});
    }
    save(fig, "torques.png");
  } else {
    skip("torques.png", "no drive_command samples");
  }
  if (!loop.t.empty() || !p50.t.empty()) {
    plot::Figure fig(1000, 500);
    plot::Axes& a = fig.axes();
    a.title("loop latency: joint_state k published -> drive_command k published")
        .xlabel(x_label)
        .ylabel("latency [us]")
        .legend(plot::Corner::kTopRight);
    if (!loop.t.empty())
      a.line(loop.t, loop.v,
             {plot::categorical(0), 1.0, plot::Dash::kSolid, "per cycle (source timestamps)"});
    if (!p50.t.empty()) {
      a.line(p50.t, p50.v, {plot::categorical(1), 1.5, plot::Dash::kDashed, "gateway p50"});
      a.line(p99.t, p99.v, {plot::categorical(3), 1.5, plot::Dash::kDashed, "gateway p99"});
    }
    save(fig, "loop_latency.png");
  } else {
    skip("loop_latency.png", "no joint_state + drive_command or drive_status samples");
  }
  if (written == 0) throw std::runtime_error(file + ": nothing to plot");
  return 0;
#endif
}

}  // namespace pkm::cli
