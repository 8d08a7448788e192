#pragma once
// The singularity atlas report (paper §2.2, Examples 2 and 3) that `pkm atlas` writes, as a
// library for the command line, tests and benches: for each actuation, the singular curves
// over the configuration manifold and the workspace, the special points (pleats, umbrellas,
// unstable points) with their classification, the forward-kinematics solution count (two
// actuators) and the condition of G^T per working mode (three or more), written as
// DIR/atlas.json, DIR/<actuators>_*.csv and DIR/*.png (radians in JSON and CSV, degrees in
// the plots). The command line only parses its options and prints the summary.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkm/kinematics/geometry.hpp"
#include "pkm/singularity/atlas.hpp"

namespace pkm::atlas {

/// What `pkm atlas` analyses without --actuated: every subset with one drive lost (when
/// there are more than two actuators), the last actuator dropped first (theta1,theta2, the
/// paper's Example 2, leads for the rig), then the full actuation.
std::vector<kin::Geometry> defaultActuations(const kin::Geometry& base);

struct ReportRequest {
  std::string config;                     ///< the config file, as atlas.json names it
  std::vector<kin::Geometry> actuations;  ///< analysed in this order
  bool actuated_given = false;        ///< atlas.json's "actuated": the first (given) or the last
  std::vector<kin::Branch> branches;  ///< working modes (empty: all 2^N)
  int grid = 321;                     ///< workspace grid nodes along the longer side
  std::filesystem::path dir;          ///< created if missing
  double elapsed_before_s = 0.0;      ///< added to elapsed_s (e.g. the config's load)
  /// Progress, fraction 0..1 and the stage in words (optional).
  std::function<void(double, const std::string&)> progress;
};

struct Report {
  nlohmann::json json;  ///< what atlas.json holds
  std::filesystem::path json_path;
  std::vector<std::string> files;  ///< CSV and PNG files written, atlas.json aside
  std::size_t special_points = 0;  ///< over every analysis
  double elapsed_s = 0.0;
};

/// Builds every actuation's atlas and writes the report into r.dir. Throws
/// std::runtime_error naming the directory or file it cannot write.
Report writeReport(const ReportRequest& r);

}  // namespace pkm::atlas
