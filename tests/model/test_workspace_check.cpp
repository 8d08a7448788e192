// The config loader's closure and controllability check (pkm/model/workspace_check.hpp):
// every shipped config and the N-chain variants pass; chains that cannot meet, three chains
// that meet in pairs but never all together, and an actuation with rank G^T < 2 everywhere are
// refused in one line naming the file, line and key. Checked independently: the exact closure
// test against a brute-force grid search over seeded random mechanisms, and rank loss with
// libs/kinematics' own G^T (kin::actuationJacobianT).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/SVD>

#include "n_chain_rig.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"
#include "pkm/model/workspace_check.hpp"

namespace pkm::model {
namespace {

struct ChainSpec {
  double x, y, l2, l1;
  int branch;
};

std::string yaml(const std::vector<ChainSpec>& chains, const std::string& actuated) {
  std::ostringstream y;
  y.precision(17);
  y << "mechanism:\n  name: t\n  chains:\n";
  for (const auto& c : chains) {
    y << "    - base: [" << c.x << ", " << c.y << "]\n"
      << "      proximal: {length: " << c.l2 << ", mass: 0.5, com: 0.0, inertia: 0.004}\n"
      << "      distal: {length: " << c.l1 << ", mass: 0.3, com: 0.0, inertia: 0.001}\n"
      << "      branch: " << c.branch << "\n";
  }
  y << "  end_effector: {mass: 0.2, chain: 1}\n  actuated: [" << actuated << "]\n";
  return y.str();
}

// What the loader says, or "" when it accepts the text.
std::string loadError(const std::string& text, int* line = nullptr, std::string* key = nullptr) {
  try {
    parseMechanism(text, "bad.yaml");
  } catch (const ConfigError& e) {
    if (line != nullptr) *line = e.line();
    if (key != nullptr) *key = e.key();
    return e.what();
  }
  return "";
}

TEST(WorkspaceCheck, EveryShippedConfigAndTheNChainVariantsPass) {
  for (const char* path :
       {PKM_RIG_CONFIG, PKM_RIG_CAN_CONFIG, PKM_FOUR_CHAIN_CONFIG, PKM_FOUR_CHAIN_CAN_CONFIG}) {
    const WorkspaceCheck c = checkWorkspace(loadMechanism(path));
    EXPECT_EQ(c.problem, WorkspaceCheck::Problem::kNone) << path << ": " << c.reason;
    EXPECT_GT(c.usable_points, 1000) << path;
    EXPECT_GT(c.best_normal_ratio, 0.5) << path;
  }
  for (int n = 2; n <= kMaxChains; ++n) EXPECT_NO_THROW(test::evenChains(n)) << n;
  for (int k = 1; k <= 2; ++k) EXPECT_NO_THROW(test::rigWithExtraChains(k)) << k;
}

TEST(WorkspaceCheck, ChainsThatCannotMeetAreRefusedNamingTheFileAndThePair) {
  // Bases 1.2 m apart, reaches 0.475 m each.
  int line = 0;
  std::string key;
  const std::string e = loadError(
      yaml({{0, 0, 0.3, 0.175, 1}, {1.2, 0, 0.3, 0.175, -1}}, "theta1, theta2"), &line, &key);
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(e.rfind("bad.yaml:", 0), 0u) << e;
  EXPECT_EQ(key, "mechanism.chains");
  EXPECT_EQ(line, 4);  // the chains sequence (its first item)
  EXPECT_NE(e.find("cannot close anywhere: chains 1 and 2 cannot meet"), std::string::npos) << e;
  // Chain 2 (reach 0.1 m) inside chain 1's hole (|0.3 - 0.05| = 0.25 m), bases 0.02 m apart.
  const std::string hole =
      loadError(yaml({{0, 0, 0.3, 0.05, 1}, {0.02, 0, 0.06, 0.04, -1}}, "theta1, theta2"));
  EXPECT_NE(hole.find("chain 2 (reach 0.1 m) stays inside chain 1's unreachable inner circle"),
            std::string::npos)
      << hole;
}

TEST(WorkspaceCheck, ThreeChainsThatMeetInPairsButNotTogetherAreRefused) {
  // Bases on an equilateral triangle of side s, reach R = 0.475 m: every pair meets
  // (s < 2R), all three only when the circumradius s / sqrt(3) <= R.
  const auto tri = [](double s) {
    return yaml({{0, 0, 0.3, 0.175, 1},
                 {s, 0, 0.3, 0.175, -1},
                 {s / 2, s * std::sqrt(3.0) / 2, 0.3, 0.175, 1}},
                "theta1, theta2, theta3");
  };
  const std::string far = loadError(tri(0.84));  // circumradius 0.485 m
  EXPECT_NE(far.find("every two of them can meet, but no point is within reach of all 3"),
            std::string::npos)
      << far;
  EXPECT_EQ(loadError(tri(0.80)), "");  // circumradius 0.462 m
}

// Independent of the exact test: is some node of a fine grid inside every annulus?
bool bruteForceCloses(const Mechanism& m, double margin) {
  const int n = 600;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d X(-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n);
      bool all = true;
      for (const Chain& c : m.chains) {
        const double r = (X - c.base).norm();
        const double lo = std::fabs(c.proximal.length - c.distal.length);
        const double hi = c.proximal.length + c.distal.length;
        all = all && r > lo + margin && r < hi - margin;
      }
      if (all) return true;
    }
  }
  return false;
}

TEST(WorkspaceCheck, TheExactClosureTestAgreesWithABruteForceSearch) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> pos(-0.4, 0.4);
  std::uniform_real_distribution<double> len(0.05, 0.35);
  int closing = 0, not_closing = 0;
  for (int t = 0; t < 300; ++t) {
    std::vector<ChainSpec> chains;
    const int n = 2 + t % 3;
    for (int i = 0; i < n; ++i) chains.push_back({pos(rng), pos(rng), len(rng), len(rng), 1});
    Mechanism m;
    for (const auto& c : chains) {
      Chain ch;
      ch.base = {c.x, c.y};
      ch.proximal.length = c.l2;
      ch.distal.length = c.l1;
      m.chains.push_back(ch);
    }
    m.actuated = {0, 1};
    const bool exact = checkWorkspace(m).problem != WorkspaceCheck::Problem::kCannotClose;
    // A region with room for a 5 mm margin must be found; none at all, never.
    if (bruteForceCloses(m, 5e-3)) {
      EXPECT_TRUE(exact) << t;
    }
    if (exact && !bruteForceCloses(m, 0.0)) {
      // The grid (3.3 mm) may miss a sliver; the exact test may only find one that is thin.
      EXPECT_TRUE(bruteForceCloses(m, -5e-3)) << t;
    }
    (exact ? closing : not_closing)++;
  }
  EXPECT_GT(closing, 50);
  EXPECT_GT(not_closing, 50);
}

TEST(WorkspaceCheck, AnActuationWithRankLossEverywhereIsRefused) {
  // Chains 1 and 2 identical (same base, links and working mode): phi1 = phi2 everywhere, so
  // theta1 and theta2 give the same normal e(phi) and G^T has rank 1 at every point.
  const std::vector<ChainSpec> twins = {{0, 0, 0.3, 0.175, 1}, {0, 0, 0.3, 0.175, 1}};
  int line = 0;
  std::string key;
  const std::string e = loadError(yaml(twins, "theta1, theta2"), &line, &key);
  EXPECT_EQ(key, "mechanism.actuated") << e;
  EXPECT_EQ(line, 13) << e;
  EXPECT_NE(e.find("actuating theta1,theta2 leaves the mechanism uncontrollable everywhere"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  // libs/kinematics agrees: sigma_min / sigma_max of its G^T is ~0 wherever the chains reach.
  Mechanism m;
  for (const auto& c : twins) {
    Chain ch;
    ch.base = {c.x, c.y};
    ch.proximal.length = c.l2;
    ch.distal.length = c.l1;
    m.chains.push_back(ch);
  }
  m.actuated = {0, 1};
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  int checked = 0;
  for (double x = -0.45; x <= 0.45; x += 0.05) {
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      kin::JointVector q;
      if (kin::inverseKinematics(g, {x, y}, g.branch, q) != kin::Status::kOk) continue;
      if (std::fabs(std::sin(q(g.phi(0)) - q(g.theta(0)))) < 0.05) continue;
      kin::VelocityMap J;
      ASSERT_EQ(kin::velocityMap(g, q, J), kin::Status::kOk);
      kin::ActuationJacobianT GT;
      kin::actuationJacobianT(g, J, GT);
      const Eigen::MatrixXd M = GT;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
      EXPECT_LT(svd.singularValues()(1) / svd.singularValues()(0), 1e-9) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  // The same pair in opposite working modes is controllable, and so is theta1 with phi2.
  EXPECT_EQ(loadError(yaml({{0, 0, 0.3, 0.175, 1}, {0, 0, 0.3, 0.175, -1}}, "theta1, theta2")), "");
  EXPECT_EQ(loadError(yaml(twins, "theta1, phi2")), "");
}

TEST(WorkspaceCheck, ChainsThatCloseOnlyStretchedAreRefused) {
  // Bases 0.95 m apart, reaches 0.475 m: they meet at one point, both chains stretched.
  const std::string e =
      loadError(yaml({{0, 0, 0.3, 0.175, 1}, {0.95, 0, 0.3, 0.175, -1}}, "theta1, theta2"));
  EXPECT_NE(e.find("the chains close only where one of them is stretched or folded"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace pkm::model
