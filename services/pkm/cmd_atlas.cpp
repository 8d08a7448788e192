// pkm atlas: parses its options and prints the summary; the report itself (the atlas of each
// actuation as JSON, CSV and PNG plots) is services/atlas_report (pkm::atlas_report).

#include <chrono>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "atlas_report.hpp"
#include "cli_common.hpp"

namespace pkm::cli {

void declareAtlas(CLI::App& c) {
  cmdline::setProse(
      c,
      "The singularity atlas (paper §2.2): for an actuation, the singular curves over the\n"
      "configuration manifold and the workspace, the special points found on them and their\n"
      "type (fold, pleat, umbrella, unstable), the forward-kinematics solution count across the\n"
      "actuator plane (two actuators) and log10 cond(G^T) over the workspace per working mode.\n"
      "Without --actuated: the config's actuation and, when it has more than two actuators,\n"
      "also every subset with one actuator less (the degraded modes with one drive lost; for\n"
      "the three-chain rig theta1,theta2 (the paper's Example 2), theta1,theta3 and\n"
      "theta2,theta3), the subsets first, the full actuation last.\n"
      "Writes DIR/atlas.json, DIR/<actuators>_*.csv and DIR/*.png (angles in radians in the\n"
      "JSON and CSV files, degrees in the plots).\n");
  declareConfig(c);
  cmdline::value(c, "out", "DIR", "where the report is written")->required();
  declareActuated(c);
  cmdline::value(c, "branch", "B[/B...]",
                 "working modes to analyse, e.g. +1,-1,-1/-1,-1,-1, or all")
      ->default_str("all 2^N");
  cmdline::value(c, "grid", "N", "workspace grid nodes along the longer side, 21..4001")
      ->default_str("321");
  cmdline::flag(c, "quiet", "no progress bar on stderr");
}

namespace {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void update(double fraction, const std::string& stage) {
    if (!enabled_) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_percent_ && stage == last_stage_) return;
    last_percent_ = percent;
    last_stage_ = stage;
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '=');
    bar.resize(static_cast<std::size_t>(width), ' ');
    std::string line = "\r[" + bar + "] " + std::to_string(percent) + "% " + stage;
    if (line.size() < 78) line.resize(78, ' ');
    std::cerr << line << std::flush;
  }
  void finish() {
    if (enabled_) std::cerr << "\n";
  }

 private:
  bool enabled_;
  int last_percent_ = -1;
  std::string last_stage_;
};

}  // namespace

int runAtlas(const Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const model::Mechanism m = loadConfig(args);
  const kin::Geometry base = kin::Geometry::fromMechanism(m);
  atlas::ReportRequest request;
  request.config = args.get("config");
  request.dir = args.get("out");
  request.grid = static_cast<int>(args.number("grid", 321));
  if (request.grid < 21 || request.grid > 4001) throw UsageError("--grid must be in 21..4001");
  request.actuated_given = args.has("actuated");
  request.actuations = request.actuated_given
                           ? std::vector<kin::Geometry>{base.withActuated(
                                 parseJointList(args.get("actuated"), base.num_chains))}
                           : atlas::defaultActuations(base);
  if (args.has("branch") && args.get("branch") != "all") {
    const std::string text = args.get("branch");
    std::size_t pos = 0;
    while (true) {
      const auto slash = text.find('/', pos);
      try {
        request.branches.push_back(kin::parseBranch(
            text.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos),
            base.num_chains));
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--branch: ") + e.what());
      }
      if (slash == std::string::npos) break;
      pos = slash + 1;
    }
  }
  ProgressBar bar(!args.has("quiet"));
  request.progress = [&bar](double f, const std::string& stage) { bar.update(f, stage); };
  request.elapsed_before_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const atlas::Report report = atlas::writeReport(request);
  bar.finish();
  std::printf("%zu special point(s); wrote %s and %zu file(s) in %.1f s\n", report.special_points,
              report.json_path.string().c_str(), report.files.size(), report.elapsed_s);
  return 0;
}

}  // namespace pkm::cli
