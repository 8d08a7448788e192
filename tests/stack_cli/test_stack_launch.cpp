// `pkm launch sim` with stand-in service executables (fake_service, symlinked into a bin
// directory as pkm-sim-gateway, pkm-estimator, pkm-controller, pkm-supervisor): prefixed
// logs, "stack up", clean Ctrl-C shutdown, the policies when a service dies, SIGKILL after
// the grace period, no orphans even when pkm itself is killed, and the demo's report.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fake_stack.hpp"
#include "lose_realtime.hpp"
#include "pkm/process/cpus.hpp"
#include "run_command.hpp"
#include "stack_priorities.hpp"
#include "stack_test_util.hpp"

namespace pkm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kPkm = PKM_EXE;
constexpr auto kSafety = 120s;  // a hung test fails instead of hanging; never a timing check
const char* const kRoles[] = {"gateway", "estimator", "controller", "supervisor"};

/// A scratch directory with the fake service executables and a pid directory.
struct FakeInstall {
  fs::path root;
  fs::path bin;
  fs::path pids;
  FakeInstall() {
    root = fs::temp_directory_path() /
           ("pkm-launch-test-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    bin = root / "bin";
    pids = root / "pids";
    fs::create_directories(bin);
    fs::create_directories(pids);
    for (const char* exe :
         {"pkm-sim-gateway", "pkm-estimator", "pkm-controller", "pkm-supervisor"}) {
      fs::create_symlink(PKM_FAKE_SERVICE, bin / exe);
    }
  }
  ~FakeInstall() { fs::remove_all(root); }

  std::vector<std::string> launch(std::vector<std::string> extra,
                                  const std::string& profiles = PKM_PROFILES) const {
    std::vector<std::string> a = {kPkm,
                                  "launch",
                                  "sim",
                                  "--bin-dir",
                                  bin.string(),
                                  "--domain",
                                  std::to_string(test::testDomain()),
                                  "--config",
                                  PKM_RIG_CONFIG,
                                  "--dds-profiles",
                                  profiles};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  std::vector<std::string> env(std::vector<std::string> more = {}) const {
    more.push_back("PKM_FAKE_PID_DIR=" + pids.string());
    return more;
  }
  /// The pids the fakes wrote (only those that got as far).
  std::vector<pid_t> servicePids() const {
    std::vector<pid_t> out;
    for (const char* r : kRoles) {
      std::ifstream in(pids / (std::string(r) + ".pid"));
      pid_t p = 0;
      if (in >> p) out.push_back(p);
    }
    return out;
  }
};

void expectAllGone(const std::vector<pid_t>& pids) {
  for (pid_t p : pids) EXPECT_TRUE(test::waitGone(p, 10000ms)) << "service pid " << p << " left";
}

struct Said {
  std::string out, err;
};

// Launches the fakes with `args` (run by `wrapper`, e.g. prlimit, if given), waits for "stack
// up", then Ctrl-C (SIGINT): the launcher must exit 0. What it printed.
Said upThenCtrlC(const FakeInstall& fake, const std::vector<std::string>& args,
                 std::vector<std::string> wrapper = {}) {
  const std::vector<std::string> pkm = fake.launch(args);
  wrapper.insert(wrapper.end(), pkm.begin(), pkm.end());
  test::Child launch(wrapper, fake.env());
  if (!launch.readUntil("[launch] stack up", kSafety)) {
    ADD_FAILURE() << "no stack up\n" << launch.out() << launch.err();
    return {};
  }
  EXPECT_EQ(kill(launch.pid(), SIGINT), 0);
  const int status = launch.wait(kSafety);
  EXPECT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  return {launch.out(), launch.err()};
}

// The real-time default's start-up lines: every fake at SCHED_FIFO 80, the supervisor at 70;
// `placed` as --cpus auto (the gateway on the last CPU, the others on the one before it, the
// estimator there at N-2, and pkm's CPUs line), else every one on any CPU and no CPUs line.
void expectRealtimePlacement(const std::string& out, bool placed) {
  const std::vector<int> cpus = process::allowedCpus();
  ASSERT_TRUE(!placed || cpus.size() >= 2);
  const std::string gateway = placed ? std::to_string(cpus.back()) : "any";
  const std::string rest = placed ? std::to_string(cpus[cpus.size() - 2]) : "any";
  for (const char* r : kRoles) {
    const std::string role = r;
    const std::string prio = role == "supervisor"              ? "70"
                             : (role == "estimator" && placed) ? "78"
                                                               : "80";
    EXPECT_NE(out.find("fake " + role + " up on domain " + std::to_string(test::testDomain()) +
                       ", rt-priority " + prio + ", participant profile (default), cpus " +
                       (role == "gateway" ? gateway : rest) + "\n"),
              std::string::npos)
        << r << (placed ? " placed\n" : " not placed\n") << out;
  }
  if (placed) {
    EXPECT_NE(out.find("[launch] CPUs: gateway " + gateway +
                       "; estimator, controller, supervisor " + rest + "\n"),
              std::string::npos)
        << out;
  } else {
    EXPECT_EQ(out.find("[launch] CPUs:"), std::string::npos) << out;
  }
}

TEST(StackLaunch, StackUpThenCtrlCStopsEveryServiceCleanly) {
  FakeInstall fake;
  test::Child launch(fake.launch({}), fake.env());
  ASSERT_TRUE(launch.readUntil("[launch] stack up", kSafety)) << launch.out() << launch.err();
  const auto pids = fake.servicePids();
  ASSERT_EQ(pids.size(), 4u);
  ASSERT_EQ(kill(launch.pid(), SIGINT), 0);
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  const std::string& out = launch.out();
  for (const char* r : kRoles) {
    EXPECT_NE(out.find("[" + std::string(r) + "] fake " + r + " up on domain " +
                       std::to_string(test::testDomain())),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("[" + std::string(r) + "] fake " + r + ": stopped after"), std::string::npos)
        << out;
    EXPECT_NE(launch.err().find("[" + std::string(r) + "] fake " + r + ": a line on stderr"),
              std::string::npos)
        << launch.err();
  }
  EXPECT_NE(out.find("[launch] stack up: gateway, estimator, controller, supervisor on domain"),
            std::string::npos);
  EXPECT_NE(out.find("[launch] stopped: every service exited cleanly"), std::string::npos);
  // Real-time mode by default, placed as --cpus auto; on one CPU nothing is placed, nor where
  // SCHED_FIFO 80 is refused (as chrt, util-linux, finds).
  expectRealtimePlacement(out, process::allowedCpus().size() >= 2 && test::chrtGranted());
  expectAllGone(pids);
}

// Where SCHED_FIFO is refused (no CAP_SYS_NICE, no RLIMIT_RTPRIO: a container's or an
// unprivileged user's lot), real-time mode places nothing by default and says why, in one line
// on stderr: each service would run with normal scheduling, three of them pinned to one CPU.
// --cpus auto, asked for, still places.
TEST(StackLaunch, RefusedRealTimePlacesNothingUnlessAsked) {
  std::vector<std::string> without = {"/usr/bin/prlimit", "--rtprio=0:0"};
  if (geteuid() == 0)
    without = {"/usr/bin/setpriv", "--bounding-set", "-sys_nice", "/usr/bin/prlimit",
               "--rtprio=0:0"};
  for (const bool asked : {false, true}) {
    FakeInstall fake;
    const Said said = upThenCtrlC(
        fake, asked ? std::vector<std::string>{"--cpus", "auto"} : std::vector<std::string>{},
        without);
    const std::string refused =
        "[launch] SCHED_FIFO priority 80 is refused here (Operation not permitted): the services "
        "are not placed (--cpus none) and run with normal scheduling\n";
    EXPECT_EQ(said.err.find(refused) != std::string::npos, !asked) << said.err;
    SCOPED_TRACE(asked ? "--cpus auto" : "the default");
    expectRealtimePlacement(said.out, asked && process::allowedCpus().size() >= 2);
    expectAllGone(fake.servicePids());
  }
}

// Placement is a default of SCHED_FIFO only: --cpus none in real-time mode, and
// --rt-priority 0, leave every service to the kernel.
TEST(StackLaunch, NoneOrNormalSchedulingPlacesNothing) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--cpus", "none"},
                                               std::vector<std::string>{"--rt-priority", "0"}}) {
    FakeInstall fake;
    const std::string out = upThenCtrlC(fake, args).out;
    const std::string n = args[1] == "0" ? "0" : "80";
    for (const char* r : kRoles) {
      const std::string prio = std::string("supervisor") == r && n != "0" ? "70" : n;
      EXPECT_NE(out.find("fake " + std::string(r) + " up on domain " +
                         std::to_string(test::testDomain()) + ", rt-priority " + prio +
                         ", participant profile (default), cpus any\n"),
                std::string::npos)
          << args[0] << " " << args[1] << " " << r << "\n"
          << out;
    }
    EXPECT_EQ(out.find("[launch] CPUs:"), std::string::npos) << out;
    expectAllGone(fake.servicePids());
  }
}

// --cpus G:R places the gateway and the others as asked, none and the lock-step default nowhere,
// auto the gateway on the last CPU and the others on the one before it (one CPU: nowhere). The rule
// of the priorities, at every N: each service's Fast DDS threads run one below its cycle thread,
// or with it when secured on one CPU (svc::applyRealtime). On one CPU with the controller, the
// estimator's cycle must be below the controller's Fast DDS threads, which take the ee_state it
// sends; left to the kernel it stays with the loop's others. The supervisor below the loop; all
// valid SCHED_FIFO priorities, or 0 (normal scheduling) for all at N = 0.
TEST(StackPriorities, TheControllerTakesEeStateAboveTheEstimatorsCycleOnTheirCpu) {
  using stack_client::servicePriority;
  for (const bool shared : {false, true}) {
    for (const char* s : {"gateway", "estimator", "controller", "supervisor", "emulator"}) {
      EXPECT_EQ(servicePriority(s, 0, shared), 0) << s;
    }
    for (int n = 1; n <= 99; ++n) {
      const int estimator = servicePriority("estimator", n, shared);
      const int controller = servicePriority("controller", n, shared);
      EXPECT_EQ(servicePriority("gateway", n, shared), n);
      EXPECT_EQ(controller, n);
      EXPECT_EQ(servicePriority("emulator", n, shared), n);
      EXPECT_GE(estimator, 1) << n;
      if (!shared) {
        EXPECT_EQ(estimator, n);
      } else if (n >= 3) {
        EXPECT_GT(controller - 1, estimator) << n;
      }
      EXPECT_EQ(servicePriority("supervisor", n, shared), std::max(0, n - 10)) << n;
      EXPECT_LT(servicePriority("supervisor", n, shared), estimator) << n;
    }
  }
}

// In real-time mode, placed with the estimator and controller on one CPU, the estimator gets
// N-2; on several CPUs (left to the kernel there) N.
TEST(StackLaunch, TheEstimatorRunsBelowTheControllerWhereTheyShareOneCpu) {
  const std::vector<int> cpus = process::allowedCpus();
  ASSERT_FALSE(cpus.empty());
  const std::string a = std::to_string(cpus.front()), b = std::to_string(cpus.back());
  const std::string all = process::formatCpuList(cpus);
  struct Case {
    std::string cpus, estimator;
  };
  for (const Case& c :
       {Case{b + ":" + a, "78"}, Case{b + ":" + all, cpus.size() == 1 ? "78" : "80"}}) {
    FakeInstall fake;
    const std::string out = upThenCtrlC(fake, {"--cpus", c.cpus}).out;
    for (const char* r : kRoles) {
      const std::string prio = std::string("supervisor") == r  ? "70"
                               : std::string("estimator") == r ? c.estimator
                                                               : "80";
      EXPECT_NE(out.find("fake " + std::string(r) + " up on domain " +
                         std::to_string(test::testDomain()) + ", rt-priority " + prio + ","),
                std::string::npos)
          << c.cpus << " " << r << "\n"
          << out;
    }
    expectAllGone(fake.servicePids());
  }
}

TEST(StackLaunch, TheCpusArePassedOnAsAsked) {
  const std::vector<int> cpus = process::allowedCpus();
  ASSERT_FALSE(cpus.empty());
  const std::string a = std::to_string(cpus.front()), b = std::to_string(cpus.back());
  struct Case {
    std::vector<std::string> args;
    std::string gateway, rest;
  };
  for (const Case& c : {Case{{"--cpus", b + ":" + a}, b, a}, Case{{"--cpus", "none"}, "any", "any"},
                        Case{{}, "any", "any"}, Case{{"--cpus", "auto"}, "?", "?"}}) {
    FakeInstall fake;
    std::vector<std::string> args = {"--lockstep", "--cycles", "30"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    test::Child launch(fake.launch(args), fake.env());
    const int status = launch.wait(kSafety);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
    std::string gateway = c.gateway, rest = c.rest;
    if (gateway == "?") {  // auto
      gateway = cpus.size() >= 2 ? b : "any";
      rest = cpus.size() >= 2 ? std::to_string(cpus[cpus.size() - 2]) : "any";
    }
    for (const char* r : kRoles) {
      const std::string want = std::string("gateway") == r ? gateway : rest;
      EXPECT_NE(launch.out().find("[" + std::string(r) + "] fake " + r + " up on domain " +
                                  std::to_string(test::testDomain()) +
                                  " (lock-step), rt-priority 0, participant profile (default), "
                                  "cpus " +
                                  want + "\n"),
                std::string::npos)
          << r << "\n"
          << launch.out();
    }
    if (gateway != "any") {
      EXPECT_NE(launch.out().find("[launch] CPUs: gateway " + gateway +
                                  "; estimator, controller, supervisor " + rest + "\n"),
                std::string::npos)
          << launch.out();
    }
    expectAllGone(fake.servicePids());
  }
}

TEST(StackLaunch, ADeadServiceIsReportedAndTheOthersKeepRunning) {
  FakeInstall fake;
  test::Child launch(fake.launch({}), fake.env({"PKM_FAKE_EXIT=estimator:3"}));
  ASSERT_TRUE(launch.readUntil("the other services keep running", kSafety))
      << launch.out() << launch.err();
  EXPECT_NE(launch.err().find("[launch] estimator exited unexpectedly (exit status 3)"),
            std::string::npos)
      << launch.err();
  EXPECT_NE(launch.out().find("[estimator] fake estimator: exiting with 3 as told"),
            std::string::npos);
  const auto pids = fake.servicePids();
  ASSERT_EQ(kill(launch.pid(), SIGTERM), 0);
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << "a service died: not a clean run";
  for (const char* r : {"gateway", "controller", "supervisor"}) {
    EXPECT_NE(launch.out().find("[" + std::string(r) + "] fake " + r + ": stopped after"),
              std::string::npos)
        << r << " should have run until SIGTERM\n"
        << launch.out();
  }
  expectAllGone(pids);
}

TEST(StackLaunch, WhenTheGatewayDiesTheStackIsStopped) {
  FakeInstall fake;
  test::Child launch(fake.launch({}), fake.env({"PKM_FAKE_EXIT=gateway:4"}));
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(launch.err().find("[launch] gateway exited unexpectedly (exit status 4)"),
            std::string::npos)
      << launch.err();
  EXPECT_NE(launch.err().find("stopping the stack"), std::string::npos);
  expectAllGone(fake.servicePids());
}

// The data-sharing segments (/dev/shm/fast_datasharing_<GUID prefix>_<entity>) of one
// process: bytes 4-5 of the prefix hold the low 16 bits of its pid.
int dataSharingSegmentsOf(pid_t pid) {
  char tag[16];
  std::snprintf(tag, sizeof tag, ".%02x.%02x.", pid & 0xff, (pid >> 8) & 0xff);
  int n = 0;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fast_datasharing_01.0f.", 0) == 0 && name.substr(28, 7) == tag) ++n;
  }
  return n;
}

TEST(StackLaunch, AServiceThatIgnoresSignalsIsKilledAfterTheGraceAndShmIsCleaned) {
  FakeInstall fake;
  // pkm's profiles turn data-sharing off; a site profile may turn it on (AUTO), and then the
  // launcher must clean up after a process it had to kill.
  std::string xml;
  {
    std::ifstream in(PKM_PROFILES);
    std::stringstream ss;
    ss << in.rdbuf();
    xml = ss.str();
  }
  const std::string off = "<data_sharing><kind>OFF</kind></data_sharing>";
  ASSERT_NE(xml.find(off), std::string::npos);
  for (auto at = xml.find(off); at != std::string::npos; at = xml.find(off, at)) {
    xml.replace(at, off.size(), "<data_sharing><kind>AUTOMATIC</kind></data_sharing>");
  }
  const fs::path profiles = fake.root / "data-sharing-profiles.xml";
  std::ofstream(profiles) << xml;
  test::Child launch(fake.launch({"--grace", "0.5"}, profiles.string()),
                     fake.env({"PKM_FAKE_STUBBORN=controller"}));
  ASSERT_TRUE(launch.readUntil("[launch] stack up", kSafety)) << launch.out() << launch.err();
  const auto pids = fake.servicePids();
  std::ifstream in(fake.pids / "controller.pid");
  pid_t controller = 0;
  ASSERT_TRUE(in >> controller);
  ASSERT_GT(dataSharingSegmentsOf(controller), 0) << "the controller's writers use no data-sharing";
  ASSERT_EQ(kill(launch.pid(), SIGINT), 0);
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(launch.err().find("[launch] controller did not stop in time: SIGKILL"),
            std::string::npos)
      << launch.err();
  EXPECT_NE(launch.out().find("fastdds shm clean"), std::string::npos) << launch.out();
  // The stubborn controller does not keep the gateway (stopped after the others) from its
  // clean stop: its stage waits for the one before only a share of the grace.
  EXPECT_NE(launch.out().find("[launch] gateway stopped (exit status 0)"), std::string::npos)
      << launch.out() << launch.err();
  EXPECT_EQ(launch.err().find("gateway did not stop in time"), std::string::npos) << launch.err();
  expectAllGone(pids);
  EXPECT_EQ(dataSharingSegmentsOf(controller), 0) << "segments of the killed controller are left";
}

TEST(StackLaunch, KillingPkmItselfLeavesNoOrphans) {
  FakeInstall fake;
  test::Child launch(fake.launch({}), fake.env());
  ASSERT_TRUE(launch.readUntil("[launch] stack up", kSafety)) << launch.out() << launch.err();
  const auto pids = fake.servicePids();
  ASSERT_EQ(pids.size(), 4u);
  ASSERT_EQ(kill(launch.pid(), SIGKILL), 0);
  launch.wait(kSafety);
  expectAllGone(pids);  // PR_SET_PDEATHSIG: each service got SIGTERM
}

TEST(StackLaunch, CyclesAndLockstepArePassedOnAndTheGatewaysEndStopsTheStack) {
  FakeInstall fake;
  test::Child launch(fake.launch({"--lockstep", "--cycles", "30"}), fake.env());
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  EXPECT_NE(launch.out().find("[gateway] fake gateway up on domain " +
                              std::to_string(test::testDomain()) + " (lock-step), rt-priority 0"),
            std::string::npos)
      << launch.out();
  EXPECT_NE(launch.out().find("--lockstep --cycles 30"), std::string::npos) << launch.out();
  EXPECT_NE(launch.out().find("[launch] gateway finished its 30 cycles"), std::string::npos);
  expectAllGone(fake.servicePids());
}

// --plant reaches the sim gateway, and only the gateway.
TEST(StackLaunch, ThePlantIsPassedToTheGateway) {
  FakeInstall fake;
  test::Child launch(fake.launch({"--lockstep", "--cycles", "30", "--plant", "mujoco"}),
                     fake.env());
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  EXPECT_NE(launch.out().find("[gateway] fake gateway: plant mujoco"), std::string::npos)
      << launch.out();
  expectAllGone(fake.servicePids());
}

// --dds-participant reaches every service, and pkm's own observer uses it too: in a profiles
// file whose participant profile has another name (and no pkm_participant), the stack comes
// up only if every participant, the observer included, asks for that name.
TEST(StackLaunch, TheParticipantProfileIsPassedOnAndUsedByTheObserver) {
  FakeInstall fake;
  std::ifstream in(PKM_PROFILES);
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "profile_name=\"pkm_participant\"";
  ASSERT_NE(xml.find(from), std::string::npos);
  xml.replace(xml.find(from), from.size(), "profile_name=\"pkm_site_participant\"");
  const fs::path profiles = fake.root / "site-profiles.xml";
  std::ofstream(profiles) << xml;
  test::Child launch(
      fake.launch({"--lockstep", "--cycles", "30", "--dds-participant", "pkm_site_participant"},
                  profiles.string()),
      fake.env());
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  for (const char* s : {"gateway", "estimator", "controller", "supervisor"}) {
    EXPECT_NE(launch.out().find(std::string("[") + s + "] fake " + s + " up on domain " +
                                std::to_string(test::testDomain()) +
                                " (lock-step), rt-priority 0, participant profile "
                                "pkm_site_participant"),
              std::string::npos)
        << launch.out();
  }
  EXPECT_NE(launch.out().find("[launch] stack up"), std::string::npos) << launch.out();
  expectAllGone(fake.servicePids());
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

TEST(StackLaunch, DemoReportsWhatTheServicesPublished) {
  FakeInstall fake;
  const fs::path out = fake.root / "demo";
  test::Child launch(
      fake.launch({"--demo", "--demo-duration", "0.5", "--out", out.string(), "--timeout", "20"}),
      fake.env());
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << launch.out() << launch.err();
  EXPECT_NE(launch.out().find("[launch] demo: enabled, mode READY"), std::string::npos)
      << launch.out();
  EXPECT_NE(launch.out().find("[launch] demo passed"), std::string::npos);
  const json r = readJson(out / "report.json");
  EXPECT_TRUE(r["passed"]) << r.dump(2);
  EXPECT_TRUE(r["accepted"]);
  EXPECT_EQ(r["trajectory"]["kind"], "CIRCLE");
  EXPECT_EQ(r["trajectory"]["center_x"], 0.30);
  EXPECT_EQ(r["trajectory"]["center_y"], 0.0);
  EXPECT_EQ(r["trajectory"]["radius"], 0.08);
  EXPECT_EQ(r["trajectory"]["frequency"], 1.0);
  // The fake controller's error is (3, 4) mm on every sample.
  EXPECT_GT(r["tracking"]["samples"].get<int>(), 0);
  EXPECT_NEAR(r["tracking"]["rms_error_m"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(r["tracking"]["max_error_m"].get<double>(), 0.005, 1e-12);
  // The fake end-effector stands at the circle's centre: the plan's approach covers the
  // radius, 0.08 m, in max(0.5 s, 1.9 x 0.08 m / 0.1 m/s) (trajectory_plan.cpp's rule); the
  // plot labels the samples before it as the approach.
  EXPECT_NEAR(r["tracking"]["approach_s"].get<double>(), 1.52, 1e-9) << r.dump(2);
  // The fake gateway's fixed latency figures, passed through.
  EXPECT_EQ(r["latency"]["p50_us"], test::kFakeP50);
  EXPECT_EQ(r["latency"]["p99_us"], test::kFakeP99);
  EXPECT_EQ(r["latency"]["p999_us"], test::kFakeP999);
  EXPECT_EQ(r["latency"]["max_us"], test::kFakeMax);
  EXPECT_EQ(r["latency"]["late_cycles"], test::kFakeLateCycles);
  EXPECT_GT(r["ee_state"]["samples"].get<int>(), 0);
  EXPECT_EQ(r["ee_state"]["sigma_min_min"], 2.5);
  std::ifstream csv(out / "tracking_error.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,error_x_m,error_y_m,error_m");
  int rows = 0;
  while (std::getline(csv, row)) {
    EXPECT_NE(row.find(",0.003,0.004,0.005"), std::string::npos) << row;
    ++rows;
  }
  EXPECT_EQ(rows, r["tracking"]["samples"].get<int>());
#ifdef PKM_HAVE_PLOT
  EXPECT_EQ(r["files"]["plot"], "tracking_error.png");
  EXPECT_GT(fs::file_size(out / "tracking_error.png"), 1000u);
#else
  EXPECT_TRUE(r["files"]["plot"].is_null());
#endif
  expectAllGone(fake.servicePids());
}

TEST(StackLaunch, DemoFailsWhenTheSupervisorRejectsTheCircle) {
  FakeInstall fake;
  const fs::path out = fake.root / "demo";
  test::Child launch(
      fake.launch({"--demo", "--demo-duration", "0.5", "--out", out.string(), "--timeout", "20"}),
      fake.env({"PKM_FAKE_REJECT=1"}));
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(launch.err().find("rejected: fake: rejected"), std::string::npos) << launch.err();
  const json r = readJson(out / "report.json");
  EXPECT_FALSE(r["passed"]);
  EXPECT_FALSE(r["accepted"]);
  ASSERT_FALSE(r["failures"].empty());
  EXPECT_NE(r["failures"][0].get<std::string>().find("rejected"), std::string::npos);
  expectAllGone(fake.servicePids());
}

// An estimator whose ee_state writer is matched but sends nothing: the stack is up, and the
// demo does not start a run it could not record; it says which topic stayed silent.
TEST(StackLaunch, DemoFailsBeforeEnablingWhenATopicItRecordsStaysSilent) {
  FakeInstall fake;
  const fs::path out = fake.root / "demo";
  test::Child launch(
      fake.launch({"--demo", "--demo-duration", "0.5", "--out", out.string(), "--timeout", "1"}),
      fake.env({"PKM_FAKE_SILENT=estimator"}));
  const int status = launch.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << launch.out() << launch.err();
  EXPECT_NE(launch.out().find("[launch] stack up"), std::string::npos) << launch.out();
  EXPECT_EQ(launch.out().find("enabling"), std::string::npos) << launch.out();
  EXPECT_NE(launch.err().find("no ee_state sample reached pkm within 1 s of the stack being up"),
            std::string::npos)
      << launch.err();
  const json r = readJson(out / "report.json");
  EXPECT_FALSE(r["passed"]);
  ASSERT_EQ(r["failures"].size(), 1u) << r.dump(2);
  EXPECT_EQ(r["failures"][0], "no ee_state sample reached pkm within 1 s of the stack being up");
  expectAllGone(fake.servicePids());
}

void expectCleanError(const test::CommandResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(StackLaunch, ErrorsBeforeAnythingStarts) {
  auto run = [](const std::string& a) { return test::runCommand(kPkm + " launch " + a); };
  expectCleanError(run(""), 2, "say what to launch");
  expectCleanError(run("rig"), 2, "unknown launch target 'rig'");
  expectCleanError(run("sim --out /tmp/x"), 2, "--out goes with --demo");
  expectCleanError(run("sim --services gateway,nope"), 2, "unknown service 'nope'");
  expectCleanError(run("sim --demo --services gateway"), 2, "--demo needs all four services");
  expectCleanError(run("sim --bin-dir /nonexistent"), 1,
                   "cannot find the gateway executable pkm-sim-gateway (tried "
                   "/nonexistent/pkm-sim-gateway");
  expectCleanError(run("sim --config /nonexistent.yaml"), 1,
                   "/nonexistent.yaml: config file not found");
  expectCleanError(run("sim --plant ode"), 2, "--plant: unknown plant 'ode'");
  expectCleanError(run("can-sim --plant mujoco"), 2, "--plant goes with sim");
  expectCleanError(run("sim --cpus 1"), 2,
                   "--cpus: '1' is not auto, none or G:R (CPU lists, e.g. 3:2)");
  expectCleanError(run("sim --cpus 1:x"), 2,
                   "--cpus: '1:x' is not auto, none or G:R ('x' is not a CPU number or range N-M)");
  const std::string first = std::to_string(process::allowedCpus().front());
  const std::string beyond = std::to_string(process::allowedCpus().back() + 1);
  expectCleanError(run("sim --cpus " + first + ":" + beyond), 2,
                   "--cpus: '" + first + ":" + beyond + "' names CPU " + beyond +
                       ", not one pkm may use (" + process::formatCpuList(process::allowedCpus()) +
                       ")");
}

}  // namespace
}  // namespace pkm
