// `pkm atlas` end to end: run the built binary into a temporary directory, parse atlas.json,
// check the paper's pleat and umbrella are among the special points with their types, and that
// every PNG it lists is a valid PNG. Error cases exit non-zero with one line. The four-chain
// variant: the full actuation and every subset with a drive lost are analysed, and the singular
// sets reported are checked against G^T of libs/kinematics on a grid of its own.

#include <cairo.h>
#include <gtest/gtest.h>
#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"

namespace {

using namespace pkm;

struct CommandResult {
  int code;
  std::string err;
};

CommandResult run(const std::string& args) {
  const auto err_path = std::filesystem::temp_directory_path() / "pkm_atlas_stderr.txt";
  const std::string cmd =
      std::string(PKM_BINARY) + " " + args + " >/dev/null 2>" + err_path.string();
  const int status = std::system(cmd.c_str());
  std::ifstream in(err_path);
  std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, err};
}

double angleErrorDeg(const nlohmann::json& p, const double (&ref)[6]) {
  double e = 0.0;
  for (int j = 0; j < 6; ++j) {
    const double v = j < 3 ? p["theta"][j].get<double>() : p["phi"][j - 3].get<double>();
    const double d = std::remainder(v - ref[j] * std::numbers::pi / 180.0, 2 * std::numbers::pi);
    e = std::fmax(e, std::fabs(d) * 180.0 / std::numbers::pi);
  }
  return e;
}

TEST(CliAtlas, DefaultRunFindsPleatAndUmbrellaAndWritesPngs) {
  const auto dir = std::filesystem::temp_directory_path() / "pkm_atlas_cli_test";
  std::filesystem::remove_all(dir);
  const CommandResult r = run("atlas --quiet --config " PKM_RIG_CONFIG " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir / "atlas.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["actuated"], nlohmann::json({"theta1", "theta2", "theta3"}));
  // Every pair (a drive lost: Example 2 first), then the full actuation.
  ASSERT_EQ(j["analyses"].size(), 4u);
  EXPECT_EQ(j["analyses"][0]["actuated"], nlohmann::json({"theta1", "theta2"}));
  EXPECT_EQ(j["analyses"][1]["actuated"], nlohmann::json({"theta1", "theta3"}));
  EXPECT_EQ(j["analyses"][2]["actuated"], nlohmann::json({"theta2", "theta3"}));
  EXPECT_EQ(j["analyses"][3]["actuated"], nlohmann::json({"theta1", "theta2", "theta3"}));
  const double pleat[6] = {-89.5714, 151.0059, -139.2934, 56.0716, 236.0716, -139.2934};
  const double umbrella[6] = {85.8751, 148.8911, 211.1089, -58.7512, -238.7512, -238.7512};
  bool found_pleat = false;
  bool found_umbrella = false;
  for (const auto& p : j["special_points"]) {
    ASSERT_TRUE(p.contains("type") && p.contains("x") && p.contains("y") && p.contains("branch"));
    if (angleErrorDeg(p, pleat) < 0.01) {
      found_pleat = true;
      EXPECT_EQ(p["type"], "pleat");
      EXPECT_EQ(p["actuated"], nlohmann::json({"theta1", "theta2"}));
      EXPECT_EQ(p["fk_solutions"], 1);
    }
    if (angleErrorDeg(p, umbrella) < 0.01) {
      found_umbrella = true;
      EXPECT_EQ(p["type"], "umbrella");
      EXPECT_EQ(p["branch"], nlohmann::json({-1, -1, -1}));
    }
  }
  EXPECT_TRUE(found_pleat);
  EXPECT_TRUE(found_umbrella);
  int pngs = 0;
  for (const auto& f : j["files"]) {
    const auto path = dir / f.get<std::string>();
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    if (path.extension() != ".png") continue;
    std::ifstream png(path, std::ios::binary);
    char sig[8] = {};
    png.read(sig, 8);
    EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
    cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
    EXPECT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS) << path;
    EXPECT_GT(cairo_image_surface_get_width(s), 100);
    cairo_surface_destroy(s);
    ++pngs;
  }
  EXPECT_GE(pngs, 5);
  EXPECT_TRUE(std::filesystem::exists(dir / "singularities.png"));
  std::filesystem::remove_all(dir);
}

// ---- the four-chain variant -------------------------------------------------------------

// sigma_min / sigma_max of G^T (libs/kinematics, eq. 1) with its rows normalised, at q; NaN
// where G^T is not defined. Row-normalised: an actuated chain near stretched / folded makes a
// row large without a rank loss.
double normalisedRatio(const kin::Geometry& g, const kin::JointVector& q) {
  kin::VelocityMap J;
  if (kin::velocityMap(g, q, J) != kin::Status::kOk) return std::nan("");
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g, J, GT);
  Eigen::MatrixXd M(GT);
  for (Eigen::Index r = 0; r < M.rows(); ++r) M.row(r).normalize();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  return svd.singularValues()(1) / svd.singularValues()(0);
}

// As above, at X in working mode b, with every chain at least `margin` from stretched/folded.
double ratioAt(const kin::Geometry& g, const Eigen::Vector2d& X, const kin::Branch& b,
               double margin) {
  kin::JointVector q;
  if (kin::inverseKinematics(g, X, b, q) != kin::Status::kOk) return std::nan("");
  for (int i = 0; i < g.num_chains; ++i) {
    if (std::fabs(std::sin(q(g.phi(i)) - q(g.theta(i)))) < margin) return std::nan("");
  }
  return normalisedRatio(g, q);
}

kin::JointVector jointsOf(const nlohmann::json& p, int n) {
  kin::JointVector q(2 * n);
  for (int i = 0; i < n; ++i) {
    q(i) = p["theta"][i].get<double>();
    q(n + i) = p["phi"][i].get<double>();
  }
  return q;
}

kin::Branch branchOf(const nlohmann::json& b) {
  kin::Branch out;
  out.size = static_cast<int>(b.size());
  for (int i = 0; i < out.size; ++i) out.set(i, b[i].get<int>());
  return out;
}

bool onChart(const kin::Branch& point, const kin::Branch& chart) {
  for (int i = 0; i < chart.size; ++i) {
    if (point[i] != 0 && point[i] != chart[i]) return false;
  }
  return true;
}

std::vector<int> jointsNamed(const nlohmann::json& names, int n) {
  std::vector<int> out;
  for (const auto& name : names) out.push_back(*model::parseJointName(name.get<std::string>(), n));
  return out;
}

std::vector<kin::Branch> everyBranch(int n) {
  std::vector<kin::Branch> out;
  for (int mask = 0; mask < (1 << n); ++mask) {
    kin::Branch b;
    b.size = n;
    for (int i = 0; i < n; ++i) b.set(i, (mask >> i) & 1 ? -1 : 1);
    out.push_back(b);
  }
  return out;
}

TEST(CliAtlas, FourChainVariantAnalysesEveryThreeActuatorSubset) {
  const auto dir = std::filesystem::temp_directory_path() / "pkm_atlas_four_chain";
  std::filesystem::remove_all(dir);
  const CommandResult r =
      run("atlas --quiet --grid 121 --config " PKM_FOUR_CHAIN_CONFIG " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir / "atlas.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json all = {"theta1", "theta2", "theta3", "theta4"};
  EXPECT_EQ(j["actuated"], all);
  ASSERT_EQ(j["analyses"].size(), 5u);
  std::set<nlohmann::json> subsets;
  for (int k = 0; k < 4; ++k) subsets.insert(j["analyses"][k]["actuated"]);
  const std::set<nlohmann::json> expected = {{"theta1", "theta2", "theta3"},
                                             {"theta1", "theta2", "theta4"},
                                             {"theta1", "theta3", "theta4"},
                                             {"theta2", "theta3", "theta4"}};
  EXPECT_EQ(subsets, expected);
  EXPECT_EQ(j["analyses"][4]["actuated"], all);
  for (const auto& f : j["files"]) EXPECT_TRUE(std::filesystem::exists(dir / f.get<std::string>()));

  const kin::Geometry g = kin::Geometry::fromMechanism(model::loadMechanism(PKM_FOUR_CHAIN_CONFIG));
  const int n = g.num_chains;
  int rank_one_points = 0;
  for (const auto& a : j["analyses"]) {
    const kin::Geometry ga = g.withActuated(jointsNamed(a["actuated"], n));
    // Every rank-1 point reported: G^T of libs/kinematics has rank 1 there.
    std::vector<std::pair<kin::Branch, Eigen::Vector2d>> reported;
    for (const auto& p : a["special_points"]) {
      bool actuation = false;
      for (const auto& c : p["components"]) actuation = actuation || c == "actuation";
      if (!actuation) continue;
      const double ratio = normalisedRatio(ga, jointsOf(p, n));
      EXPECT_LT(ratio, 1e-6) << a["actuated"] << " " << p.dump();
      reported.emplace_back(branchOf(p["branch"]), Eigen::Vector2d(p["x"], p["y"]));
      ++rank_one_points;
    }
    // Off those points G^T keeps rank 2: on a 5 mm grid of its own in every working mode, a
    // node where the row-normalised G^T is near rank 1 (ratio < 0.01) lies within 2 cm of a
    // reported rank-1 point of that working mode.
    int nodes = 0, low = 0;
    for (const kin::Branch& b : everyBranch(n)) {
      for (double x = -0.2; x <= 0.7; x += 0.005) {
        for (double y = -0.5; y <= 0.5; y += 0.005) {
          const double ratio = ratioAt(ga, {x, y}, b, 0.02);
          if (!std::isfinite(ratio)) continue;
          ++nodes;
          if (ratio >= 0.01) continue;
          ++low;
          bool near = false;
          for (const auto& [pb, X] : reported) {
            near = near || (onChart(pb, b) && (X - Eigen::Vector2d(x, y)).norm() < 0.02);
          }
          EXPECT_TRUE(near) << a["actuated"] << " branch " << kin::formatBranch(b) << " at (" << x
                            << ", " << y << "): ratio " << ratio << " and no reported point";
        }
      }
    }
    EXPECT_GT(nodes, 1000) << a["actuated"];
    // The grid does see the reported rank-1 points (not an empty check).
    if (!reported.empty()) {
      EXPECT_GT(low, 0) << a["actuated"];
    }
    std::printf("%s: %zu rank-1 point(s), %d of %d grid nodes near rank 1\n",
                a["actuated"].dump().c_str(), reported.size(), low, nodes);
  }
  std::printf("four-chain atlas: %d rank-1 point(s) of G^T over the 3- and 4-actuator sets\n",
              rank_one_points);
  std::filesystem::remove_all(dir);
}

// One pair of the four-chain variant (two drives lost, theta2 and theta3): its singular curves
// are where det G^T of libs/kinematics vanishes, and only there.
TEST(CliAtlas, FourChainPairSingularCurvesAreWhereDetGtVanishes) {
  const auto dir = std::filesystem::temp_directory_path() / "pkm_atlas_four_chain_pair";
  std::filesystem::remove_all(dir);
  const CommandResult r =
      run("atlas --quiet --actuated theta1,theta4 --config " PKM_FOUR_CHAIN_CONFIG " --out " +
          dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const kin::Geometry g = kin::Geometry::fromMechanism(model::loadMechanism(PKM_FOUR_CHAIN_CONFIG))
                              .withActuated(std::vector<int>{0, 3});
  const int n = g.num_chains;
  // The actuation curves' points from the CSV (curve,component,type,"branch",x,y,q...,h).
  std::ifstream csv(dir / "theta1_theta4_curves.csv");
  ASSERT_TRUE(csv.good());
  std::string line;
  std::getline(csv, line);
  std::vector<std::pair<kin::Branch, Eigen::Vector2d>> points;
  int on_curve = 0;
  while (std::getline(csv, line)) {
    const auto q0 = line.find('"');
    const auto q1 = line.find('"', q0 + 1);
    std::vector<std::string> head, tail;
    std::stringstream a(line.substr(0, q0)), b(line.substr(q1 + 2));
    for (std::string f; std::getline(a, f, ',');) head.push_back(f);
    for (std::string f; std::getline(b, f, ',');) tail.push_back(f);
    if (head.size() < 2 || head[1] != "actuation") continue;
    const kin::Branch br = kin::parseBranch(line.substr(q0 + 1, q1 - q0 - 1), n);
    ASSERT_GE(tail.size(), static_cast<std::size_t>(2 + 2 * n));
    kin::JointVector q(2 * n);
    for (int k = 0; k < 2 * n; ++k) q(k) = std::stod(tail[static_cast<std::size_t>(2 + k)]);
    // On the curve: G^T of the pair has rank 1 (where it is defined).
    const double ratio = normalisedRatio(g, q);
    if (std::isfinite(ratio)) {
      EXPECT_LT(ratio, 1e-6) << line;
      ++on_curve;
    }
    points.emplace_back(br, Eigen::Vector2d(std::stod(tail[0]), std::stod(tail[1])));
  }
  ASSERT_GT(points.size(), 100u);
  EXPECT_GT(on_curve, 100);
  // Everywhere det G^T (row-normalised) changes sign between two neighbours of a 4 mm grid, a
  // curve point of that working mode lies within 1 cm; and such crossings exist.
  const double h = 0.004;
  const auto det = [&](const Eigen::Vector2d& X, const kin::Branch& b) {
    kin::JointVector q;
    if (kin::inverseKinematics(g, X, b, q) != kin::Status::kOk) return std::nan("");
    // Away from the chart's edges (a chain stretched or folded), where the atlas clips its
    // curves within a grid cell.
    for (int i = 0; i < n; ++i) {
      if (std::fabs(std::sin(q(g.phi(i)) - q(g.theta(i)))) < 0.1) return std::nan("");
    }
    kin::VelocityMap J;
    if (kin::velocityMap(g, q, J) != kin::Status::kOk) return std::nan("");
    kin::ActuationJacobianT GT;
    kin::actuationJacobianT(g, J, GT);
    const Eigen::Vector2d r0 = GT.row(0).normalized(), r1 = GT.row(1).normalized();
    return r0.x() * r1.y() - r0.y() * r1.x();
  };
  int crossings = 0;
  for (const kin::Branch& b : everyBranch(n)) {
    for (double x = -0.2; x <= 0.7; x += h) {
      for (double y = -0.5; y <= 0.5; y += h) {
        const double d0 = det({x, y}, b);
        if (!std::isfinite(d0)) continue;
        for (const Eigen::Vector2d& step : {Eigen::Vector2d(h, 0), Eigen::Vector2d(0, h)}) {
          const double d1 = det(Eigen::Vector2d(x, y) + step, b);
          if (!std::isfinite(d1) || d0 * d1 > 0.0) continue;
          ++crossings;
          bool near = false;
          for (const auto& [pb, X] : points) {
            near = near || (pb == b && (X - Eigen::Vector2d(x, y)).norm() < 0.01);
          }
          EXPECT_TRUE(near) << "branch " << kin::formatBranch(b) << " (" << x << ", " << y
                            << "): det G^T changes sign, no curve point within 1 cm";
        }
      }
    }
  }
  EXPECT_GT(crossings, 50);
  std::printf("theta1,theta4: %zu curve points, %d sign changes of det G^T on the grid\n",
              points.size(), crossings);
  std::filesystem::remove_all(dir);
}

TEST(CliAtlas, ErrorsExitNonZeroWithOneLine) {
  const auto dir = std::filesystem::temp_directory_path() / "pkm_atlas_cli_err";
  for (const std::string& args :
       {std::string("atlas --quiet --config " PKM_RIG_CONFIG " --out /proc/no/such/dir"),
        std::string("atlas --quiet --config " PKM_RIG_CONFIG " --actuated theta1,theta9 --out ") +
            dir.string(),
        std::string("atlas --quiet --config " PKM_RIG_CONFIG " --branch +1,-1 --out ") +
            dir.string(),
        std::string("atlas --quiet --config " PKM_RIG_CONFIG)}) {
    const CommandResult r = run(args);
    EXPECT_NE(r.code, 0) << args;
    ASSERT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
