// pkm ik / pkm fk from the command line: JSON shape, agreement with independent checks,
// and one clear line with a non-zero exit on bad input.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "test_rig.hpp"

namespace pkm {
namespace {

using nlohmann::json;

const std::string kPkm = PKM_EXE;
const std::string kRig = PKM_RIG_CONFIG;

json runJson(const std::string& args) {
  const auto r = test::runCommand(kPkm + " " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out);
}

Eigen::MatrixXd matrixOf(const json& j) {
  Eigen::MatrixXd m(j.size(), j[0].size());
  for (std::size_t r = 0; r < j.size(); ++r) {
    for (std::size_t c = 0; c < j[r].size(); ++c) m(r, c) = j[r][c].get<double>();
  }
  return m;
}

// One line on stderr, non-zero exit, no stack trace.
void expectCleanError(const std::string& args, const std::string& needle) {
  const auto r = test::runCommand(kPkm + " " + args);
  EXPECT_NE(r.exit_code, 0) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliIk, AnglesReachThePointAndMatricesAreConsistent) {
  const double x = 0.33, y = -0.04;
  const json j = runJson("ik --config " + kRig + " --x 0.33 --y -0.04 --json");
  ASSERT_EQ(j["theta"].size(), 3u);
  ASSERT_EQ(j["phi"].size(), 3u);
  const double l2 = 0.3, l1 = 0.175;
  const Eigen::Vector2d bases[3] = {{0, 0}, {0.46, -0.155}, {0.46, 0.155}};
  const int branch[3] = {1, -1, -1};
  for (int i = 0; i < 3; ++i) {
    const double th = j["theta"][i], ph = j["phi"][i];
    const Eigen::Vector2d tip = bases[i] + l2 * Eigen::Vector2d(std::cos(th), std::sin(th)) +
                                l1 * Eigen::Vector2d(std::cos(ph), std::sin(ph));
    EXPECT_NEAR(tip.x(), x, 1e-12);
    EXPECT_NEAR(tip.y(), y, 1e-12);
    EXPECT_EQ(std::sin(ph - th) > 0 ? 1 : -1, branch[i]);
  }
  const Eigen::MatrixXd GT = matrixOf(j["GT"]);
  const Eigen::MatrixXd Gt = matrixOf(j["G_tilde"]);
  ASSERT_EQ(GT.rows(), 3);
  ASSERT_EQ(Gt.cols(), 3);
  EXPECT_LT((Gt * GT - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(GT);
  EXPECT_NEAR(j["sigma_min"].get<double>(), svd.singularValues()(1), 1e-9);
  EXPECT_NEAR(j["cond"].get<double>(), svd.singularValues()(0) / svd.singularValues()(1), 1e-9);
  // G^T row of theta_1 is e(phi_1)^T / (l2 sin(phi_1 - theta_1)) (finite-difference-free
  // closed form, from dotting the tip velocity with e(phi_1)).
  const double th1 = j["theta"][0], ph1 = j["phi"][0];
  EXPECT_NEAR(GT(0, 0), std::cos(ph1) / (l2 * std::sin(ph1 - th1)), 1e-9);
}

TEST(CliIk, BranchAndActuationOptions) {
  const json j = runJson("ik --config " + kRig +
                         " --x 0.3 --y 0.0 --branch -1,+1,+1 --actuated theta1,phi2 --json");
  EXPECT_EQ(j["GT"].size(), 2u);
  for (int i = 0; i < 3; ++i) {
    const double th = j["theta"][i], ph = j["phi"][i];
    EXPECT_EQ(std::sin(ph - th) > 0 ? 1 : -1, i == 0 ? -1 : 1);
  }
}

TEST(CliFk, RecoversTheIkPoint) {
  const json ik = runJson("ik --config " + kRig + " --x 0.28 --y 0.05 --json");
  std::string angles;
  for (int i = 0; i < 3; ++i)
    angles += (i ? "," : "") + std::to_string(ik["theta"][i].get<double>());
  const json fk = runJson("fk --config " + kRig + " --angles " + angles + " --json");
  ASSERT_GE(fk["solutions"].size(), 1u);
  const json& best = fk["solutions"][0];
  EXPECT_NEAR(best["x"].get<double>(), 0.28, 1e-5);  // std::to_string keeps 6 decimals
  EXPECT_NEAR(best["y"].get<double>(), 0.05, 1e-5);
  EXPECT_EQ(best["branch"], json({1, -1, -1}));
  EXPECT_LT(best["residual"].get<double>(), 1e-5);
}

TEST(CliFk, TwoActuatorsGiveSeveralSolutionsThatAllMatch) {
  const json fk =
      runJson("fk --config " + kRig + " --actuated theta1,theta2 --angles 30,150 --degrees --json");
  const auto& sols = fk["solutions"];
  ASSERT_GE(sols.size(), 1u);
  ASSERT_LE(sols.size(), 4u);
  for (const auto& s : sols) {
    const double th1 = s["theta"][0], th2 = s["theta"][1];
    EXPECT_NEAR(th1, test::deg(30), 1e-9);
    EXPECT_NEAR(th2, test::deg(150), 1e-9);
  }
}

TEST(CliErrors, OneClearLineAndNonZeroExit) {
  expectCleanError("ik --config " + kRig + " --x 2 --y 0", "not reachable");
  expectCleanError("ik --config " + kRig + " --x 0.3 --y 0 --branch +1,-1", "bad branch");
  expectCleanError("ik --config " + kRig + " --x 0.3 --y 0 --branch +1,0,-1", "bad branch");
  expectCleanError("fk --config " + kRig + " --angles 0.1,0.2 --actuated theta1,theta9",
                   "unknown joint 'theta9'");
  expectCleanError("fk --config " + kRig + " --angles 0.1,0.2", "3 actuated joints");
  expectCleanError("ik --config " + kRig + " --x abc --y 0", "--x");
  expectCleanError("ik --config " + kRig + " --x 0.3", "--y");
  expectCleanError("ik --config /nonexistent.yaml --x 0.3 --y 0", "/nonexistent.yaml");
  expectCleanError("ik --config " + kRig + " --x 0.3 --y 0 --bogus 1", "unknown option '--bogus'");
  expectCleanError("frobnicate", "unknown command");
}

TEST(CliErrors, ConfigErrorNamesFileLineAndKey) {
  char path[] = "/tmp/pkm-bad-config-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const std::string text =
      "mechanism:\n  name: x\n  chains:\n    - base: [0, 0]\n"
      "      proximal: {length: -1, mass: 1, com: 0, inertia: 0}\n"
      "    - base: [1, 0]\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  expectCleanError(std::string("ik --config ") + path + " --x 0.3 --y 0",
                   std::string(path) + ":5: mechanism.chains[0].proximal.length: must be positive");
  std::remove(path);
}

TEST(CliHelp, EveryCommandHasHelp) {
  const auto r = test::runCommand(kPkm + " --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* cmd : {"ik", "fk"}) {
    EXPECT_NE(r.out.find(cmd), std::string::npos);
    const auto h = test::runCommand(kPkm + " " + cmd + " --help");
    EXPECT_EQ(h.exit_code, 0);
    EXPECT_NE(h.out.find("usage: pkm " + std::string(cmd)), std::string::npos);
  }
}

}  // namespace
}  // namespace pkm
