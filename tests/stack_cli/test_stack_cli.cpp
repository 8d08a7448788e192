// The stack's command line over real DDS, end to end: `pkm topics`, `pkm echo`, the operator
// commands and trajectories against a fake supervisor (fake_stack.hpp) in this process,
// `pkm status`, and their error paths. Every test process has a DDS domain of its own.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "dds_commander.hpp"
#include "dds_topic_monitor.hpp"
#include "fake_stack.hpp"
#include "run_command.hpp"
#include "stack_test_util.hpp"

namespace pkm {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

const std::string kPkm = PKM_EXE;

std::string dom() {
  return " --domain " + std::to_string(test::testDomain());
}

test::CommandResult pkm(const std::string& args) {
  return test::runCommand(kPkm + " " + args);
}

// One line on stderr, the expected exit code, nothing on stdout.
void expectCleanError(const test::CommandResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

/// The fake supervisor (and optionally the fake controller) on a thread of this process.
class FakeStackThread {
 public:
  explicit FakeStackThread(test::FakeSupervisorOptions o = {}, bool with_controller = false,
                           bool with_gateway = false)
      : participant_(test::testParticipant("fake-supervisor")),
        supervisor_(participant_, std::move(o)) {
    if (with_controller) controller_.emplace(participant_);
    if (with_gateway) gateway_.emplace(participant_);
    thread_ = std::thread([this] {
      while (!stop_) {
        supervisor_.step();  // paced by its reader's 10 ms wait
        if (controller_) controller_->step();
        if (gateway_) gateway_->step();
      }
    });
  }
  ~FakeStackThread() {
    stop_ = true;
    thread_.join();
  }
  test::FakeSupervisor& supervisor() { return supervisor_; }

 private:
  dds::Participant participant_;
  test::FakeSupervisor supervisor_;
  std::optional<test::FakeController> controller_;
  std::optional<test::FakeGateway> gateway_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------- pkm topics

TEST(StackCliTopics, ListsTheNineTopicsWithTypesAndProfilesOfTheXml) {
  const auto r = pkm("topics --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"pkm/joint_state", "pkm::msg::JointState"},
      {"pkm/ee_state", "pkm::msg::EndEffectorState"},
      {"pkm/drive_command", "pkm::msg::DriveCommand"},
      {"pkm/drive_status", "pkm::msg::DriveStatus"},
      {"pkm/trajectory", "pkm::msg::Trajectory"},
      {"pkm/supervisor_state", "pkm::msg::SupervisorState"},
      {"pkm/singularity", "pkm::msg::SingularityStatus"},
      {"pkm/operator_command", "pkm::msg::OperatorCommand"},
      {"pkm/controller_status", "pkm::msg::ControllerStatus"}};
  ASSERT_EQ(j.size(), expected.size());
  const std::string xml = readFile(PKM_PROFILES);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(j[i]["name"], expected[i].first);
    EXPECT_EQ(j[i]["type"], expected[i].second);
    for (const auto& [role, profile] : j[i]["profiles"].items()) {
      EXPECT_NE(xml.find("profile_name=\"" + profile.get<std::string>() + "\""), std::string::npos)
          << profile << " of " << expected[i].first << " is not in the profiles XML";
    }
  }
  const auto text = pkm("topics");
  ASSERT_EQ(text.exit_code, 0);
  for (const auto& [name, type] : expected) EXPECT_NE(text.out.find(name), std::string::npos);
}

TEST(StackCliTopics, LiveListsWhatIsOnTheDomain) {
  dds::Participant p(test::testParticipant("stack-cli-live-test"));
  dds::Writer<msg::DriveStatus> w(p, dds::kDriveStatusTopic, "drive_status_writer");
  dds::Reader<msg::Trajectory> rd(p, dds::kTrajectoryTopic, "trajectory_reader");
  const auto r = pkm("topics --live --duration 1.5 --json" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["domain"], test::testDomain());
  bool participant = false, writer = false, reader = false;
  for (const auto& p2 : j["participants"]) participant |= p2["name"] == "stack-cli-live-test";
  for (const auto& e : j["endpoints"]) {
    if (e["participant"] != "stack-cli-live-test") continue;
    if (e["kind"] == "writer" && e["topic"] == "pkm/drive_status") {
      writer = true;
      EXPECT_EQ(e["type"], "pkm::msg::DriveStatus");
      EXPECT_EQ(e["reliability"], "reliable");
      EXPECT_EQ(e["durability"], "transient-local");
    }
    if (e["kind"] == "reader" && e["topic"] == "pkm/trajectory") reader = true;
  }
  EXPECT_TRUE(participant) << r.out;
  EXPECT_TRUE(writer) << r.out;
  EXPECT_TRUE(reader) << r.out;
}

// ------------------------------------------------------------------------------ pkm echo

TEST(StackCliEcho, PrintsTheStateSampleOfATransientLocalWriter) {
  dds::Participant p(test::testParticipant("stack-cli-echo-test"));
  dds::Writer<msg::Trajectory> w(p, dds::kTrajectoryTopic, "trajectory_writer");
  msg::Trajectory t;
  t.id(42);
  t.kind(msg::TRAJECTORY_CIRCLE);
  t.center_x(0.31);
  t.center_y(-0.02);
  t.radius(0.07);
  t.frequency(0.5);
  t.duration(4.0);
  t.waypoint_x({0.1, 0.2});
  ASSERT_TRUE(w.write(t));
  // Written before pkm echo starts: transient-local delivers it to the late reader.
  const auto r = pkm("echo pkm/trajectory --count 1 --json --timeout 10" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["id"], 42);
  EXPECT_EQ(j["kind"], "CIRCLE");
  EXPECT_EQ(j["center_x"], 0.31);
  EXPECT_EQ(j["center_y"], -0.02);
  EXPECT_EQ(j["radius"], 0.07);
  EXPECT_EQ(j["frequency"], 0.5);
  EXPECT_EQ(j["duration"], 4.0);
  EXPECT_EQ(j["waypoint_x"], json({0.1, 0.2}));

  msg::SupervisorState s;
  s.mode(msg::MODE_HOLD);
  s.reason("echo test");
  s.active_joints({0, 2});
  dds::Writer<msg::SupervisorState> sw(p, dds::kSupervisorStateTopic, "supervisor_state_writer");
  ASSERT_TRUE(sw.write(s));
  const auto text = pkm("echo supervisor_state --count 1 --timeout 10" + dom());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("mode: HOLD\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("reason: echo test\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("active_joints: [0,2]\n"), std::string::npos) << text.out;
}

TEST(StackCliEcho, DecodesBestEffortCyclicSamplesFieldByField) {
  dds::Participant p(test::testParticipant("stack-cli-echo-test"));
  dds::Writer<msg::JointState> w(p, dds::kJointStateTopic, "joint_state_writer");
  test::Child echo({kPkm, "echo", "joint_state", "--count", "3", "--json", "--domain",
                    std::to_string(test::testDomain())});
  ASSERT_TRUE(w.waitForReaders(1, 10000ms));
  // Best effort: publish until pkm echo has printed three samples (paced by its output).
  std::uint64_t cycle = 0;
  for (int i = 0; i < 2000 && std::count(echo.out().begin(), echo.out().end(), '\n') < 3; ++i) {
    msg::JointState js;
    js.stamp().cycle(++cycle);
    js.stamp().time_ns(static_cast<long long>(cycle) * 1000000);
    js.joint({0, 1, 2});
    js.position({0.5, -0.25, static_cast<double>(cycle)});
    js.drive_state({msg::DRIVE_ENABLED, msg::DRIVE_QUICK_STOP, msg::DRIVE_FAULT});
    w.write(js);
    echo.pumpFor(5ms);
  }
  ASSERT_EQ(echo.wait(10000ms), 0) << echo.err();
  std::istringstream lines(echo.out());
  std::string line;
  std::uint64_t last = 0;
  int n = 0;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    const std::uint64_t c = j["stamp"]["cycle"];
    EXPECT_GT(c, last);  // in order
    last = c;
    EXPECT_EQ(j["stamp"]["time_ns"], static_cast<long long>(c) * 1000000);
    EXPECT_EQ(j["joint"], json({0, 1, 2}));
    EXPECT_EQ(j["position"], json({0.5, -0.25, static_cast<double>(c)}));
    EXPECT_EQ(j["drive_state"], json({"ENABLED", "QUICK_STOP", "FAULT"}));
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST(StackCliEcho, ErrorsAreOneLine) {
  expectCleanError(pkm("echo nope" + dom()), 2, "unknown topic 'nope'");
  expectCleanError(pkm("echo" + dom()), 2, "give exactly one TOPIC");
  expectCleanError(pkm("echo joint_state ee_state" + dom()), 2, "unexpected argument 'ee_state'");
  expectCleanError(pkm("echo joint_state --count 0" + dom()), 2, "--count must be a positive");
  expectCleanError(pkm("echo joint_state --domain 999"), 2, "not a DDS domain id");
  expectCleanError(pkm("echo joint_state --timeout 0.3" + dom()), 1,
                   "no sample on pkm/joint_state");
  expectCleanError(pkm("echo joint_state --timeout 5 --dds-profiles /nonexistent.xml" + dom()), 1,
                   "/nonexistent.xml: DDS profiles file not found");
}

// ------------------------------------------------------------------- operator commands

TEST(StackCliOperator, EachCommandIsSentAndConfirmedByTheSupervisorState) {
  FakeStackThread fake({}, false, /*with_gateway=*/true);
  struct Case {
    std::string cmd;
    msg::OperatorAction action;
    std::string mode;
  };
  // Each command changes the mode, so that its confirmation cannot be an earlier heartbeat.
  const std::vector<Case> cases = {{"hold", msg::OPERATOR_HOLD, "HOLD"},
                                   {"enable", msg::OPERATOR_ENABLE, "READY"},
                                   {"estop", msg::OPERATOR_ESTOP, "ESTOP"},
                                   {"reset", msg::OPERATOR_RESET, "READY"},
                                   {"estop", msg::OPERATOR_ESTOP, "ESTOP"}};
  std::uint64_t last_sequence = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto r = pkm(cases[i].cmd + " --json --timeout 10" + dom());
    ASSERT_EQ(r.exit_code, 0) << cases[i].cmd << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["mode"], cases[i].mode) << cases[i].cmd;
    const auto cmds = fake.supervisor().commands();
    ASSERT_FALSE(cmds.empty());
    EXPECT_EQ(cmds.back().action(), cases[i].action) << cases[i].cmd;
    EXPECT_GT(cmds.back().sequence_number(), last_sequence) << "sequence numbers must be fresh";
    last_sequence = cmds.back().sequence_number();
  }
  // A latched ESTOP ignores enable: a timeout that says what to do.
  expectCleanError(pkm("enable --timeout 1" + dom()), 1,
                   "did not confirm ENABLE within 1 s: mode ESTOP (operator estop); clear it "
                   "with pkm reset first");
  const auto text = pkm("reset --timeout 10" + dom());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("mode READY: operator reset"), std::string::npos) << text.out;
}

TEST(StackCliOperator, ResendsTheSameCommandUntilItIsReflected) {
  test::FakeSupervisorOptions o;
  o.drop_first_send = true;
  FakeStackThread fake(o);
  const auto r = pkm("hold --json --timeout 10" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["mode"], "HOLD");
  const auto cmds = fake.supervisor().commands();
  ASSERT_GE(cmds.size(), 2u);
  EXPECT_EQ(cmds[0].sequence_number(), cmds[1].sequence_number());
  EXPECT_EQ(cmds[1].action(), msg::OPERATOR_HOLD);
}

TEST(StackCliOperator, FaultMarksAndClearsADriveByName) {
  FakeStackThread fake;
  const auto r = pkm("fault --joint theta2 --json --timeout 10" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["mode"], "DEGRADED");
  EXPECT_EQ(j["active_joints"], json({0, 2}));
  auto cmds = fake.supervisor().commands();
  EXPECT_EQ(cmds.back().action(), msg::OPERATOR_MARK_FAULTED);
  EXPECT_EQ(cmds.back().joint(), 1);  // theta2 = index 1

  const auto text = pkm("fault --joint theta2 --clear --timeout 10" + dom());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("active joints theta1,theta2,theta3"), std::string::npos) << text.out;
  cmds = fake.supervisor().commands();
  EXPECT_EQ(cmds.back().action(), msg::OPERATOR_CLEAR_FAULTED);
  EXPECT_EQ(cmds.back().joint(), 1);
}

// The supervisor's mode does not change with enable: the gateway's drive_status must show the
// drives taken, or the command has not reached the drives.
TEST(StackCliOperator, EnableWaitsForTheGatewayToTakeTheDrives) {
  {
    FakeStackThread fake({}, false, /*with_gateway=*/true);
    const auto r = pkm("enable --json --timeout 10" + dom());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  FakeStackThread no_gateway;
  expectCleanError(pkm("enable --timeout 1" + dom()), 1,
                   "the gateway did not confirm ENABLE within 1 s: no pkm/drive_status from a "
                   "gateway");
}

TEST(StackCliOperator, GatewayReflectsEnableOnlyWhenNoDriveIsLeftDisabled) {
  msg::DriveStatus s;
  EXPECT_FALSE(stack_client::gatewayReflects(msg::OPERATOR_ENABLE, s)) << "no drives";
  s.state({msg::DRIVE_ENABLED, msg::DRIVE_DISABLED, msg::DRIVE_ENABLED});
  EXPECT_FALSE(stack_client::gatewayReflects(msg::OPERATOR_ENABLE, s));
  EXPECT_FALSE(stack_client::gatewayReflects(msg::OPERATOR_DISABLE, s));
  s.state({msg::DRIVE_ENABLED, msg::DRIVE_QUICK_STOP, msg::DRIVE_FAULT});
  EXPECT_TRUE(stack_client::gatewayReflects(msg::OPERATOR_ENABLE, s));
  s.state({msg::DRIVE_FAULT, msg::DRIVE_FAULT, msg::DRIVE_FAULT});
  EXPECT_FALSE(stack_client::gatewayReflects(msg::OPERATOR_ENABLE, s)) << "nothing to enable";
  EXPECT_TRUE(stack_client::gatewayReflects(msg::OPERATOR_DISABLE, s));
  s.state({msg::DRIVE_DISABLED, msg::DRIVE_FAULT, msg::DRIVE_DISABLED});
  EXPECT_TRUE(stack_client::gatewayReflects(msg::OPERATOR_DISABLE, s));
  EXPECT_TRUE(stack_client::gatewayReflects(msg::OPERATOR_HOLD, s)) << "not the gateway's business";
}

TEST(StackCliOperator, NoSupervisorIsATimeoutError) {
  expectCleanError(pkm("enable --timeout 0.5" + dom()), 1,
                   "no supervisor on DDS domain " + std::to_string(test::testDomain()));
}

TEST(StackCliOperator, ASupervisorThatDoesNotFollowIsATimeoutError) {
  test::FakeSupervisorOptions o;
  o.ignore_commands = true;
  FakeStackThread fake(o);
  expectCleanError(pkm("hold --timeout 1.5" + dom()), 1,
                   "the supervisor did not confirm HOLD within 1.5 s: mode READY");
  EXPECT_GE(fake.supervisor().commands().size(), 2u) << "re-sent while waiting";
}

TEST(StackCliOperator, BadArgumentsAreUsageErrors) {
  expectCleanError(pkm("fault" + dom()), 2, "missing required option --joint");
  expectCleanError(pkm("fault --joint theta9" + dom()), 2, "unknown joint 'theta9'");
  expectCleanError(pkm("enable --joint theta1" + dom()), 2, "unknown option '--joint'");
  expectCleanError(pkm("enable --timeout 0" + dom()), 2, "--timeout must be a positive");
  expectCleanError(pkm("estop extra" + dom()), 2, "unexpected argument 'extra'");
}

// ------------------------------------------------------------------------- trajectories

TEST(StackCliTrajectory, CircleIsAcceptedWithAFreshIdAndTheSentGeometry) {
  FakeStackThread fake;
  const auto r =
      pkm("circle --center 0.3,0.01 --radius 0.08 --frequency 1 --duration 2 --json "
          "--timeout 10" +
          dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["accepted"]);
  const std::uint32_t id = j["id"];
  EXPECT_NE(id, 0u);
  auto trajs = fake.supervisor().trajectories();
  ASSERT_EQ(trajs.size(), 1u);
  EXPECT_EQ(trajs[0].id(), id);
  EXPECT_EQ(trajs[0].kind(), msg::TRAJECTORY_CIRCLE);
  EXPECT_EQ(trajs[0].center_x(), 0.3);
  EXPECT_EQ(trajs[0].center_y(), 0.01);
  EXPECT_EQ(trajs[0].radius(), 0.08);
  EXPECT_EQ(trajs[0].frequency(), 1.0);
  EXPECT_EQ(trajs[0].duration(), 2.0);

  const auto m = pkm("move --x 0.32 --y -0.05 --timeout 10" + dom());
  ASSERT_EQ(m.exit_code, 0) << m.err;
  trajs = fake.supervisor().trajectories();
  ASSERT_EQ(trajs.size(), 2u);
  EXPECT_GT(trajs[1].id(), id) << "a fresh id";
  EXPECT_EQ(trajs[1].kind(), msg::TRAJECTORY_POINT_TO_POINT);
  EXPECT_EQ(trajs[1].center_x(), 0.32);
  EXPECT_EQ(trajs[1].center_y(), -0.05);
  EXPECT_EQ(trajs[1].duration(), 2.0);  // the default
  EXPECT_NE(m.out.find("trajectory " + std::to_string(trajs[1].id()) + " accepted"),
            std::string::npos)
      << m.out;
}

TEST(StackCliTrajectory, RejectionExitsOneWithTheSupervisorsReason) {
  FakeStackThread fake;
  const auto r = pkm("circle --center 0.3,0 --radius 0.2 --frequency 1 --timeout 10" + dom());
  expectCleanError(r, 1, "rejected by the supervisor: circle leaves the workspace");
  ASSERT_EQ(fake.supervisor().trajectories().size(), 1u);
  EXPECT_NE(r.out.find("rejected: circle leaves the workspace"), std::string::npos) << r.out;
}

TEST(StackCliTrajectory, WaitWithoutAControllerSendsNothingAndSaysSo) {
  FakeStackThread fake;  // a supervisor that accepts, no controller
  const auto r =
      pkm("circle --center 0.3,0 --radius 0.05 --frequency 1 --duration 1 --wait "
          "--timeout 1" +
          dom());
  expectCleanError(r, 1, "no controller on DDS domain");
  EXPECT_NE(r.err.find("pkm/controller_status"), std::string::npos) << r.err;
  EXPECT_TRUE(fake.supervisor().trajectories().empty()) << "--wait sends only to a controller";
}

// A controller_status writer that is matched but sends nothing is no controller to follow
// either: --wait needs a first sample before it sends the trajectory.
TEST(StackCliTrajectory, WaitWithASilentControllerSendsNothingAndSaysSo) {
  FakeStackThread fake;
  dds::Participant p(test::testParticipant("silent-controller"));
  dds::Writer<msg::ControllerStatus> silent(p, dds::kControllerStatusTopic,
                                            "controller_status_writer");
  const auto r =
      pkm("circle --center 0.3,0 --radius 0.05 --frequency 1 --duration 1 --wait "
          "--timeout 5" +
          dom());
  expectCleanError(r, 1,
                   "its pkm/controller_status writer matched but sent nothing within 5 s "
                   "(--wait follows the controller)");
  EXPECT_TRUE(fake.supervisor().trajectories().empty());
}

TEST(StackCliTrajectory, WaitFollowsTheControllerAndReportsTheTrackingError) {
  FakeStackThread fake({}, /*with_controller=*/true);
  const auto r = pkm("move --x 0.3 --y 0.05 --duration 0.5 --wait --json --timeout 10" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["accepted"]);
  EXPECT_TRUE(j["controller_started"]);
  EXPECT_TRUE(j["finished"]);
  // The fake controller's error is (3, 4) mm on every sample: |e| = 5 mm, RMS = max = 5 mm.
  EXPECT_GT(j["tracking"]["samples"].get<int>(), 0);
  EXPECT_NEAR(j["tracking"]["rms_error"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(j["tracking"]["max_error"].get<double>(), 0.005, 1e-12);
  EXPECT_LE(j["tracking"]["duration_s"].get<double>(), 0.5 + 0.011);
}

TEST(StackCliTrajectory, NoSupervisorAndBadArguments) {
  expectCleanError(pkm("move --x 0.3 --y 0 --timeout 0.5" + dom()), 1, "no supervisor on DDS");
  expectCleanError(pkm("move --x 0.3" + dom()), 2, "missing required option --y");
  expectCleanError(pkm("move --x 0.3 --y 0 --duration -1" + dom()), 2, "--duration must be");
  expectCleanError(pkm("circle --center 0.3 --radius 0.1 --frequency 1" + dom()), 2,
                   "--center needs X,Y");
  expectCleanError(pkm("circle --center 0.3,0 --frequency 1" + dom()), 2,
                   "missing required option --radius");
  expectCleanError(pkm("circle --center 0.3,0 --radius 0.1 --frequency 1 --wait" + dom()), 2,
                   "--wait needs a --duration");
}

// --------------------------------------------------------------------------- pkm status

TEST(StackCliStatus, SnapshotShowsTheSupervisorAndEveryTopic) {
  FakeStackThread fake({}, /*with_controller=*/true);
  const auto r = pkm("status --json --window 2" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["supervisor"].is_object()) << r.out;
  EXPECT_EQ(j["supervisor"]["mode"], "READY");
  ASSERT_TRUE(j["controller"].is_object()) << r.out;
  EXPECT_EQ(j["controller"]["rms_error"], 0.005);
  ASSERT_TRUE(j["singularity"].is_object()) << r.out;
  EXPECT_EQ(j["singularity"]["sigma_min"], 2.5);
  ASSERT_EQ(j["topics"].size(), 9u);
  for (const auto& t : j["topics"]) {
    if (t["topic"] == "pkm/controller_status" || t["topic"] == "pkm/singularity") {
      EXPECT_GT(t["samples"].get<int>(), 0) << t;
      EXPECT_GT(t["rate_hz"].get<double>(), 0.0) << t;
      EXPECT_EQ(t["writers"], 1) << t;
    }
    if (t["topic"] == "pkm/joint_state") {
      EXPECT_EQ(t["samples"], 0) << t;
    }
  }
  // A window long enough for discovery on a loaded machine (0.5 s was not, under ctest -j2).
  const auto text = pkm("status --once --window 2" + dom());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("supervisor   READY"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("pkm/controller_status"), std::string::npos) << text.out;
}

// The gateway's last rejected command, in words, in both views of pkm status.
TEST(StackCliStatus, SaysWhyTheLastCommandWasRejected) {
  FakeStackThread fake({}, false, /*with_gateway=*/true);
  const auto text = pkm("status --once --window 2" + dom());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("  rejected 1\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("\nrejection    last: stale: command for cycle 40 at cycle 42\n"),
            std::string::npos)
      << text.out;
  const auto r = pkm("status --json --window 2" + dom());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["drive_status"].is_object()) << r.out;
  EXPECT_EQ(j["drive_status"]["rejected_commands"], 1);
  EXPECT_EQ(j["drive_status"]["last_rejection"], "stale");
  EXPECT_EQ(j["drive_status"]["last_rejected_command_cycle"], 40);
  EXPECT_EQ(j["drive_status"]["last_rejection_cycle"], 42);
}

TEST(StackCliStatus, WaitReadyReportsWhatIsMissing) {
  const auto none = pkm("status --wait-ready --timeout 0.5" + dom());
  expectCleanError(none, 1, "stack not up after 0.5 s");
  EXPECT_NE(none.err.find("joint_state writer (gateway)"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("supervisor_state writer (supervisor)"), std::string::npos);

  FakeStackThread fake;  // a supervisor only: up as far as the supervisor goes
  const auto sup = pkm("status --wait-ready --services supervisor --timeout 10" + dom());
  ASSERT_EQ(sup.exit_code, 0) << sup.err;
  EXPECT_NE(sup.out.find("stack up (supervisor mode READY)"), std::string::npos) << sup.out;
  const auto all = pkm("status --wait-ready --timeout 0.5" + dom());
  expectCleanError(all, 1, "ee_state writer (estimator)");
  expectCleanError(pkm("status --wait-ready --services nope" + dom()), 2, "unknown service 'nope'");
  expectCleanError(pkm("status --services supervisor" + dom()), 2, "go with --wait-ready");
}

// ------------------------------------------------------------------------ topic monitor

// waitForSamples is what the demo waits on before it records: true only once every named
// topic has delivered a sample to the monitor, false at the timeout or on stop.
TEST(StackCliMonitor, WaitForSamplesReturnsOnceEveryNamedTopicHasDeliveredOne) {
  dds::Participant observer(test::testParticipant("monitor-observer"));
  stack_client::TopicMonitor mon(observer);
  mon.add<msg::EndEffectorState>("ee_state", dds::kEeStateTopic, "ee_state_reader");
  mon.add<msg::DriveStatus>("drive_status", dds::kDriveStatusTopic, "drive_status_reader");
  EXPECT_FALSE(mon.waitForSamples({"ee_state"}, 100ms)) << "no writer yet";
  std::atomic<bool> stop{true};
  EXPECT_FALSE(mon.waitForSamples({"ee_state"}, std::chrono::hours(1), &stop))
      << "returns on stop, not at the timeout";

  dds::Participant p(test::testParticipant("monitor-estimator"));
  test::FakeEstimator estimator(p);
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    while (!done) {
      estimator.step();
      std::this_thread::sleep_for(5ms);  // its rate, not a synchronisation
    }
  });
  EXPECT_TRUE(mon.waitForSamples({"ee_state"}, 20s));
  EXPECT_GT(mon.stats("ee_state").samples, 0u);
  EXPECT_FALSE(mon.waitForSamples({"ee_state", "drive_status"}, 100ms))
      << "drive_status has no writer";
  done = true;
  publisher.join();
}

}  // namespace
}  // namespace pkm
