// pkm track from the command line: the JSON of one run and of --compare (the Fig. 11 claim
// at the CLI level, fixed seed), the PNG, and one clear line with a non-zero exit on bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <unistd.h>
#include <string>

#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace pkm {
namespace {

using nlohmann::json;

const std::string kPkm = PKM_EXE;
const std::string kRig = PKM_RIG_CONFIG;

json runJson(const std::string& args) {
  const auto r = test::runCommand(kPkm + " track --config " + kRig + " " + args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out);
}

void expectCleanError(const std::string& args, int code, const std::string& needle) {
  const auto r = test::runCommand(kPkm + " track " + args);
  EXPECT_EQ(r.exit_code, code) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(CliTrack, OneRunReportsErrorsAndPeakTorques) {
  const json j = runJson(
      "--controller kinematic --trajectory circle --center 0.30,0.0 --radius 0.08 "
      "--frequency 1 --duration 2 --seed 3");
  ASSERT_TRUE(j.contains("rms_error"));
  const double rms = j["rms_error"];
  const double max = j["max_error"];
  EXPECT_GT(rms, 0.0);
  EXPECT_LE(rms, max);
  EXPECT_LT(max, 0.08);  // far less than the radius
  ASSERT_EQ(j["peak_torque"].size(), 3u);
  for (const auto& p : j["peak_torque"]) {
    EXPECT_GT(p.get<double>(), 0.0);
    EXPECT_LE(p.get<double>(), 5.0);
  }
  EXPECT_EQ(j["cycles"], 2000);
  EXPECT_EQ(j["controller"], "kinematic");
  EXPECT_EQ(j["plant_status"], "ok");
}

TEST(CliTrack, CompareShowsTheDynamicControllerAhead) {
  const std::string png = "/tmp/pkm-test-track-" + std::to_string(::getpid()) + ".png";
  const json j = runJson("--compare --frequency 1 --duration 3 --seed 1 --plot " + png);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["controller"], "kinematic");
  EXPECT_EQ(j["runs"][1]["controller"], "computed-torque");
  const double kin = j["runs"][0]["rms_error"];
  const double ct = j["runs"][1]["rms_error"];
  EXPECT_LE(5.0 * ct, kin);
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::remove(png.c_str());
}

// The four-chain design variant (deploy/config/four-chain.yaml, two degrees of redundancy):
// four drives, computed torque at least 5x ahead of kinematic as on the rig, torques within
// the drives' limits (the distribution over a 2-dimensional null(G)).
TEST(CliTrack, TheFourChainVariantTracksWithFourDrives) {
  const auto r = test::runCommand(kPkm + " track --config " + PKM_FOUR_CHAIN_CONFIG +
                                  " --compare --frequency 1 --duration 3 --seed 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& run : j["runs"]) {
    EXPECT_EQ(run["plant_status"], "ok") << run.dump();
    ASSERT_EQ(run["peak_torque"].size(), 4u) << run.dump();
    for (const auto& p : run["peak_torque"]) EXPECT_LE(p.get<double>(), 5.0);
  }
  const double kin = j["runs"][0]["rms_error"];
  const double ct = j["runs"][1]["rms_error"];
  EXPECT_LE(5.0 * ct, kin) << "kinematic " << kin << " m, computed torque " << ct << " m";
  EXPECT_LT(ct, 0.5e-3);
}

// --plant mujoco: the controllers against MuJoCo built from the same config, not the model
// they were designed on; the Fig. 11 claim holds there too.
TEST(CliTrack, TheMujocoPlantTracksTheDemoCircle) {
  const json j = runJson("--compare --plant mujoco --frequency 1 --duration 3 --seed 1");
  EXPECT_EQ(j["plant"], "mujoco");
  ASSERT_EQ(j["runs"].size(), 2u);
  const json& kin_run = j["runs"][0];
  const json& ct_run = j["runs"][1];
  EXPECT_EQ(kin_run["controller"], "kinematic");
  EXPECT_EQ(ct_run["controller"], "computed-torque");
  for (const json* r : {&kin_run, &ct_run}) {
    EXPECT_EQ((*r)["plant_status"], "ok");
    EXPECT_EQ((*r)["cycles"], 3000);
  }
  EXPECT_LT(ct_run["rms_error"].get<double>(), 0.5e-3);
  EXPECT_LE(5.0 * ct_run["rms_error"].get<double>(), kin_run["rms_error"].get<double>());
}

TEST(CliTrack, BadInputIsOneClearLine) {
  expectCleanError("--config " + kRig + " --controller fuzzy", 2, "unknown controller 'fuzzy'");
  expectCleanError("--config " + kRig + " --trajectory spiral", 2, "unknown --trajectory");
  expectCleanError("--config " + kRig + " --radius 0.25 --duration 2", 1, "trajectory rejected");
  expectCleanError("--config " + kRig + " --compare --controller pd", 2, "exclude each other");
  expectCleanError("--config " + kRig + " --center 0.3", 2, "--center needs two values");
  expectCleanError("--config " + kRig + " --plant gazebo", 2, "--plant: unknown plant 'gazebo'");
}

}  // namespace
}  // namespace pkm
