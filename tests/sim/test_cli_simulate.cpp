// pkm simulate from the command line: energy and closure of the written trajectory (checked
// with the chain geometry written out here), the zero-order hold of the torque rows against a
// Plant driven with the same schedule, and one clear line with a non-zero exit on bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pkm/model/config_loader.hpp"
#include "pkm/sim/plant.hpp"
#include "run_command.hpp"

namespace pkm {
namespace {

const std::string kPkm = PKM_EXE;
const std::string kRig = PKM_RIG_CONFIG;
const double l2 = 0.3, l1 = 0.175;
const Eigen::Vector2d kBase[3] = {{0, 0}, {0.46, -0.155}, {0.46, 0.155}};

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "pkm_cli_simulate_" + name;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Csv readCsv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    if (first) {
      csv.header = fields;
      first = false;
      continue;
    }
    std::vector<double> row;
    for (const auto& x : fields) row.push_back(std::stod(x));
    csv.rows.push_back(row);
  }
  return csv;
}

Csv readCsvFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return readCsv(ss.str());
}

void expectCleanError(const std::string& args, int code, const std::string& needle) {
  const auto r = test::runCommand(kPkm + " " + args);
  EXPECT_EQ(r.exit_code, code) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(CliSimulate, FreeMotionConservesEnergyAndClosure) {
  const std::string torques = tempPath("zero.csv"), out = tempPath("free_out.csv");
  writeFile(torques, "t,tau1,tau2,tau3\n0,0,0,0\n");
  const auto r = test::runCommand(kPkm + " simulate --config " + kRig +
                                  " --initial 0.30,0.02,0.25,-0.15 --torques " + torques +
                                  " --dt 0.001 --duration 2 --no-friction --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = readCsvFile(out);
  const std::vector<std::string> expected = {"t",    "x",      "y",      "vx",
                                             "vy",   "theta1", "theta2", "theta3",
                                             "phi1", "phi2",   "phi3",   "kinetic_energy"};
  EXPECT_EQ(csv.header, expected);
  ASSERT_EQ(csv.rows.size(), 2001u);
  const double E0 = csv.rows[0][11];
  EXPECT_GT(E0, 1e-3);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const auto& row = csv.rows[k];
    ASSERT_EQ(row.size(), 12u);
    EXPECT_NEAR(row[0], 1e-3 * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(row[11], E0, 1e-6 * E0) << "row " << k;
    for (int i = 0; i < 3; ++i) {
      const double th = row[5 + i], ph = row[8 + i];
      const Eigen::Vector2d tip = kBase[i] + l2 * Eigen::Vector2d(std::cos(th), std::sin(th)) +
                                  l1 * Eigen::Vector2d(std::cos(ph), std::sin(ph));
      EXPECT_LT((tip - Eigen::Vector2d(row[1], row[2])).norm(), 1e-9) << "row " << k;
    }
  }
}

// The torque rows are held between their times: the CLI's trajectory equals a Plant stepped
// with the same piecewise-constant schedule (built here from the rows).
TEST(CliSimulate, HoldsEachTorqueRowUntilTheNext) {
  const std::string torques = tempPath("steps.csv"), out = tempPath("steps_out.csv");
  writeFile(torques,
            "# a comment\nt,tau1,tau2,tau3\n0.0,0.3,-0.1,0.2\n0.0125,0,0,0\n"
            "0.03,-0.2,0.25,-0.05\n");
  const auto r =
      test::runCommand(kPkm + " simulate --config " + kRig + " --initial 0.30,0.0,0,0 --torques " +
                       torques + " --dt 0.0025 --duration 0.05 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = readCsvFile(out);
  ASSERT_EQ(csv.rows.size(), 21u);

  sim::PlantOptions o;
  o.period = 0.0025;
  sim::Plant plant;
  plant.configure(model::loadMechanism(kRig), o);
  ASSERT_EQ(plant.reset({0.30, 0.0}, {0.0, 0.0}), kin::Status::kOk);
  kin::ActuatorVector tau(3);
  for (int k = 0; k < 20; ++k) {
    const double t = 0.0025 * k;  // rows at 0, 0.0125 (= step 5), 0.03 (= step 12)
    if (t < 0.0125 - 1e-12) {
      tau << 0.3, -0.1, 0.2;
    } else if (t < 0.03 - 1e-12) {
      tau << 0, 0, 0;
    } else {
      tau << -0.2, 0.25, -0.05;
    }
    ASSERT_EQ(plant.step(tau), kin::Status::kOk);
    const auto& row = csv.rows[static_cast<std::size_t>(k + 1)];
    EXPECT_NEAR(row[1], plant.state().X.x(), 1e-13) << "step " << k;
    EXPECT_NEAR(row[2], plant.state().X.y(), 1e-13) << "step " << k;
    EXPECT_NEAR(row[3], plant.state().X_d.x(), 1e-12) << "step " << k;
    EXPECT_NEAR(row[4], plant.state().X_d.y(), 1e-12) << "step " << k;
  }
  // It moved, and the torque change shows in the velocity.
  EXPECT_GT(std::hypot(csv.rows.back()[3], csv.rows.back()[4]), 1e-4);
}

// --plant mujoco: MuJoCo built from the same config traces the same open-loop path as the
// default plant (tests/sim/test_mujoco_plant.cpp measures the tolerance at the library level).
TEST(CliSimulate, TheMujocoPlantTracesTheModelsPath) {
  const std::string torques = tempPath("profile.csv");
  std::string rows = "t,tau1,tau2,tau3\n";
  for (int k = 0; k < 50; ++k) {  // a new row every 10 ms
    const double t = 0.01 * k;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.3f,%.6f,%.6f,%.6f\n", t, 0.4 * std::sin(6.0 * t),
                  -0.3 * std::cos(10.0 * t + 0.3), 0.25 * std::sin(14.0 * t + 1.0));
    rows += buf;
  }
  writeFile(torques, rows);
  Csv runs[2];
  const char* plants[2] = {"model", "mujoco"};
  for (int p = 0; p < 2; ++p) {
    const std::string out = tempPath(std::string("plant_") + plants[p] + ".csv");
    const auto r = test::runCommand(
        kPkm + " simulate --config " + kRig + " --initial 0.30,0.02,0.2,0.1 --torques " + torques +
        " --dt 0.001 --duration 0.5 --plant " + plants[p] + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    runs[p] = readCsvFile(out);
  }
  EXPECT_EQ(runs[0].header, runs[1].header);
  ASSERT_EQ(runs[0].rows.size(), 501u);
  ASSERT_EQ(runs[1].rows.size(), 501u);
  double dev = 0.0, travel = 0.0;
  for (std::size_t k = 0; k < runs[0].rows.size(); ++k) {
    const auto &a = runs[0].rows[k], &b = runs[1].rows[k];
    EXPECT_DOUBLE_EQ(a[0], b[0]);
    dev = std::max(dev, std::hypot(a[1] - b[1], a[2] - b[2]));
    travel = std::max(travel, std::hypot(a[1] - 0.30, a[2] - 0.02));
  }
  std::printf("  |X_mujoco - X_model| <= %.3g m over 0.5 s (travel %.3g m)\n", dev, travel);
  EXPECT_GT(travel, 0.05);
  EXPECT_LT(dev, 5e-6);
}

TEST(CliSimulate, WritesToStdout) {
  const std::string torques = tempPath("one.csv");
  writeFile(torques, "0,0.1,0,0\n0.003,0.1,0,0\n");
  const auto r =
      test::runCommand(kPkm + " simulate --config " + kRig + " --initial 0.30,0.0,0,0 --torques " +
                       torques + " --dt 0.001 --integrator reduced --out -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = readCsv(r.out);
  EXPECT_EQ(csv.rows.size(), 4u);
}

TEST(CliSimulate, BadInputIsOneLineAndNonZero) {
  const std::string good = tempPath("good.csv"), out = tempPath("bad_out.csv");
  writeFile(good, "0,0,0,0\n0.01,0,0,0\n");
  const std::string base = "simulate --config " + kRig + " --out " + out;
  const std::string cols = tempPath("cols.csv"), order = tempPath("order.csv"),
                    text = tempPath("text.csv");
  writeFile(cols, "0,1,2\n");
  writeFile(order, "0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n");
  writeFile(text, "t,a,b,c\n0,1,zz,3\n");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + cols + " --dt 0.001", 1,
                   "expected 4 columns");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + order + " --dt 0.001", 1,
                   ":3: t must increase");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + text + " --dt 0.001", 1, ":2:");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques /nonexistent.csv --dt 0.001", 1,
                   "cannot open");
  expectCleanError(base + " --initial 0.9,0,0,0 --torques " + good + " --dt 0.001", 1,
                   "unreachable");
  expectCleanError(base + " --initial 0.3,0,0 --torques " + good + " --dt 0.001", 2, "--initial");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + good + " --dt 0", 2, "--dt");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + good + " --dt 0.001 --substeps 1.5",
                   2, "--substeps");
  expectCleanError(
      base + " --initial 0.3,0,0,0 --torques " + good + " --dt 0.001 --integrator euler", 2,
      "--integrator");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + good + " --dt 0.001 --plant ode", 2,
                   "--plant: unknown plant 'ode'");
  expectCleanError(base + " --initial 0.3,0,0,0 --torques " + good + " --dt 0.00105 --plant mujoco",
                   1, "whole number of MuJoCo timesteps");
}

}  // namespace
}  // namespace pkm
