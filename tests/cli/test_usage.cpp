// Every service and every bench answers --help with its usage (exit 0, nothing started) and
// rejects an unknown option with one line on stderr and exit code 2, as `pkm` does. Each run
// is under timeout(1): a binary that starts its work instead of printing usage fails here
// (bench_stack would run for three minutes) rather than hanging the suite.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "run_command.hpp"

namespace {

using pkm::test::runCommand;

struct Binary {
  std::string name;
  std::string path;
};

const std::vector<Binary>& services() {
  static const std::vector<Binary> b = {
      {"pkm-sim-gateway", PKM_SIM_GATEWAY},       {"pkm-drive-gateway", PKM_DRIVE_GATEWAY},
      {"pkm-drive-emulator", PKM_DRIVE_EMULATOR}, {"pkm-estimator", PKM_ESTIMATOR},
      {"pkm-controller", PKM_CONTROLLER},         {"pkm-supervisor", PKM_SUPERVISOR},
  };
  return b;
}

// The Google Benchmark ones (bench_main.hpp).
const std::vector<Binary>& benchmarks() {
  static const std::vector<Binary> b = {
#ifdef PKM_BENCH_KINEMATICS
      {"bench_kinematics", PKM_BENCH_KINEMATICS},
      {"bench_dynamics", PKM_BENCH_DYNAMICS},
      {"bench_control", PKM_BENCH_CONTROL},
#endif
#ifdef PKM_BENCH_CANOPEN
      {"bench_canopen", PKM_BENCH_CANOPEN},
#endif
  };
  return b;
}

pkm::test::CommandResult run(const Binary& b, const std::string& args) {
  return runCommand("timeout 20 " + b.path + " " + args + " </dev/null");
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// One line on stderr, nothing on stdout, exit code 2.
void expectUsageError(const Binary& b, const std::string& args, const std::string& line) {
  const auto r = run(b, args);
  EXPECT_EQ(r.exit_code, 2) << b.name << " " << args << "\n" << r.out << r.err;
  EXPECT_EQ(r.err, line + "\n") << b.name << " " << args;
  EXPECT_EQ(r.out, "") << b.name << " " << args;
}

TEST(Usage, EveryServiceAnswersHelp) {
  for (const auto& b : services()) {
    for (const char* flag : {"--help", "-h", "--config /nonexistent.yaml --help"}) {
      const auto r = run(b, flag);
      EXPECT_EQ(r.exit_code, 0) << b.name << " " << flag << "\n" << r.err;
      EXPECT_TRUE(startsWith(r.out, "usage: " + b.name + " ")) << b.name << "\n" << r.out;
      EXPECT_NE(r.out.find("--config FILE"), std::string::npos) << b.name << "\n" << r.out;
      EXPECT_NE(r.out.find("--domain N"), std::string::npos) << b.name << "\n" << r.out;
      EXPECT_EQ(r.err, "") << b.name << " " << flag;  // no start-up log: nothing started
    }
  }
}

TEST(Usage, ServicesListTheirOwnOptions) {
  const auto opt = [](const std::string& name, const std::string& what) {
    for (const auto& b : services()) {
      if (b.name != name) continue;
      const auto r = run(b, "--help");
      EXPECT_NE(r.out.find(what), std::string::npos) << name << "\n" << r.out;
    }
  };
  opt("pkm-controller", "--controller KIND");
  opt("pkm-drive-gateway", "--transport SPEC");
  opt("pkm-drive-emulator", "--transport SPEC");
  opt("pkm-drive-emulator", "--control PATH");
  opt("pkm-drive-emulator", "--send COMMAND");
}

TEST(Usage, EveryServiceRejectsAnUnknownOptionInOneLine) {
  for (const auto& b : services()) {
    const std::string see = " (see " + b.name + " --help)";
    expectUsageError(b, "--config x.yaml --bogus", b.name + ": unknown option '--bogus'" + see);
    expectUsageError(b, "--config x.yaml --domain",
                     b.name + ": option --domain needs a value" + see);
    expectUsageError(b, "--config x.yaml --domain 999",
                     b.name + ": --domain: '999' is not a domain id 0..232" + see);
    expectUsageError(b, "", b.name + ": missing required option --config FILE" + see);
  }
}

// A copy of the rig's config with edits (from -> to), in a file of this test's own.
std::string editedRig(const std::string& name,
                      const std::vector<std::pair<std::string, std::string>>& edits) {
  std::ifstream in(PKM_RIG_CONFIG);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string path = "/tmp/pkm-usage-" + std::to_string(getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

// A mechanism that cannot close anywhere, or whose actuation controls it nowhere: every service
// and pkm refuse it at load time with one line naming the file and the reason (exit 1).
TEST(Usage, EveryConsumerRefusesAnUnusableMechanismInOneLine) {
  const std::string far =
      editedRig("far.yaml", {{"base: [0.46, 0.155]    # A3", "base: [1.46, 0.155]    # A3"}});
  // Chain 2 a twin of chain 1 (same base, links and working mode), theta1 and theta2 actuated
  // (theta3's drive removed).
  const std::string twin =
      editedRig("twin.yaml",
                {{"base: [0.46, -0.155]   # A2", "base: [0.0, 0.0]   # A2"},
                 {"branch: -1", "branch: +1"},
                 {"actuated: [theta1, theta2, theta3]", "actuated: [theta1, theta2]"},
                 {"  - {joint: theta3, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,\n"
                  "     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}\n",
                  ""}});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {far, ": mechanism.chains: the chains cannot close anywhere: chains 1 and 3 cannot meet"},
      {twin,
       ": mechanism.actuated: actuating theta1,theta2 leaves the mechanism uncontrollable "
       "everywhere"}};
  std::vector<Binary> all = services();
  all.push_back({"pkm", std::string(PKM_EXE) + " ik --x 0.3 --y 0.0"});
  for (const auto& [file, reason] : cases) {
    for (const auto& b : all) {
      const auto r = run(b, "--config " + file + (b.name == "pkm" ? "" : " --domain 77"));
      EXPECT_EQ(r.exit_code, 1) << b.name << " " << file << "\n" << r.out << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.name << "\n" << r.err;
      EXPECT_NE(r.err.find(file + ":"), std::string::npos) << b.name << "\n" << r.err;
      EXPECT_NE(r.err.find(reason), std::string::npos) << b.name << "\n" << r.err;
    }
  }
  std::remove(far.c_str());
  std::remove(twin.c_str());
}

TEST(Usage, EveryBenchAnswersHelp) {
  if (benchmarks().empty()) GTEST_SKIP() << "built with PKM_BUILD_BENCH=OFF: no benches";
  for (const auto& b : benchmarks()) {
    for (const char* flag : {"--help", "-h"}) {
      const auto r = run(b, flag);
      EXPECT_EQ(r.exit_code, 0) << b.name << " " << flag << "\n" << r.err;
      EXPECT_TRUE(startsWith(r.out, "usage: " + b.name + " ")) << b.name << "\n" << r.out;
      EXPECT_NE(r.out.find("--benchmark_filter"), std::string::npos) << b.name << "\n" << r.out;
      EXPECT_EQ(r.out.find("BM_"), std::string::npos) << b.name << ": ran a benchmark\n" << r.out;
    }
  }
}

TEST(Usage, EveryBenchRejectsAnUnknownOptionInOneLine) {
  if (benchmarks().empty()) GTEST_SKIP() << "built with PKM_BUILD_BENCH=OFF: no benches";
  for (const auto& b : benchmarks()) {
    expectUsageError(b, "--bogus",
                     b.name + ": unknown option '--bogus' (see " + b.name + " --help)");
  }
}

#ifdef PKM_BENCH_STACK
TEST(Usage, BenchStackPrintsUsageWithoutRunning) {
  const Binary b{"bench_stack", PKM_BENCH_STACK};
  for (const char* flag : {"--help", "-h", "--seconds 1 --help"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run(b, flag);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("bench_stack %s: %.3f s\n", flag, s);  // a figure, not a criterion
    EXPECT_EQ(r.exit_code, 0) << flag << "\n" << r.out << r.err;
    EXPECT_TRUE(startsWith(r.out, "usage: bench_stack ")) << r.out;
    // Nothing ran: not even the first line of the benchmark.
    EXPECT_EQ(r.out.find("participant profile: "), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
  }
  const std::string see = " (see bench_stack --help)";
  expectUsageError(b, "--bogus", "bench_stack: unknown option '--bogus'" + see);
  expectUsageError(b, "--seconds", "bench_stack: option --seconds needs a value" + see);
  expectUsageError(b, "--seconds soon",
                   "bench_stack: --seconds: 'soon' is not a positive number" + see);
  expectUsageError(b, "--only both", "bench_stack: --only: 'both' is not loop or lockstep" + see);
  expectUsageError(b, "--rt-priority 100",
                   "bench_stack: --rt-priority: '100' is not an integer 1..99" + see);
}
#else
TEST(Usage, BenchStackPrintsUsageWithoutRunning) {
  GTEST_SKIP() << "built with PKM_BUILD_BENCH=OFF: no bench_stack";
}
#endif

}  // namespace
