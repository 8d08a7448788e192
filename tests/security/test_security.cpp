// DDS Security over real processes and real DDS: a PKI made fresh by
// deploy/security/make-pki.sh in a temporary directory; the secured lock-step stack tracks
// the demo circle as the unsecured one does; participants without credentials see no pkm
// endpoint and change nothing; the permissions hold (the estimator cannot command the drives,
// the monitor reads but cannot enable, an operator can); and bad credentials (another CA,
// expired, not yet valid, tampered or foreign-signed documents, no grant, missing files) are
// refused with exit 1 and one line naming the file, before Fast DDS sees them.

#include <sched.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <pkm_msgsPubSubTypes.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>

#include "lose_realtime.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/security.hpp"
#include "pkm/process/cpus.hpp"
#include "run_command.hpp"
#include "stack_test_util.hpp"

namespace pkm {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

const std::string kPkm = PKM_EXE;
const std::string kScript = std::string(PKM_SOURCE_DIR) + "/deploy/security/make-pki.sh";
constexpr auto kSafety = 120s;  // a hung step fails instead of hanging; never a timing check

std::string lines(const std::string& s) {
  return std::to_string(std::count(s.begin(), s.end(), '\n'));
}

// One PKI for the whole suite; a second one (another CA) and hand-made bad identities only for
// the test that needs them (ctest runs each test in a process of its own: each make-pki.sh run
// is about 3 s here).
class Pki : public ::testing::Environment {
 public:
  static fs::path& root() {
    static fs::path r;
    return r;
  }
  static fs::path dir() { return root() / "pki"; }
  static fs::path other() { return root() / "other"; }

  void SetUp() override {
    root() = fs::temp_directory_path() / ("pkm-security-test-" + std::to_string(getpid()));
    fs::remove_all(root());
    fs::create_directories(root());
    run(kScript + " " + dir().string());
  }
  void TearDown() override { fs::remove_all(root()); }

  // Identities of dir() that must be refused: foreign (another CA), expired, future (not yet
  // valid), nogrant (valid, no grant). Makes other() on the way.
  static void makeBadIdentities() {
    run(kScript + " " + other().string());
    // A certificate of another CA under a name of this PKI's directory.
    fs::create_directories(dir() / "identities" / "foreign");
    fs::copy_file(other() / "identities" / "operator" / "cert.pem",
                  dir() / "identities" / "foreign" / "cert.pem");
    fs::copy_file(other() / "identities" / "operator" / "key.pem",
                  dir() / "identities" / "foreign" / "key.pem");
    // Expired, not yet valid (openssl ca sets both dates), and valid but without a grant.
    caSigned("expired", "20200101000000Z", "20200201000000Z");
    caSigned("future", "20991201000000Z", "21000101000000Z");
    caSigned("nogrant", "", "");
  }

  static void run(const std::string& cmd) {
    const auto r = test::runCommand(cmd);
    ASSERT_EQ(r.exit_code, 0) << cmd << "\n" << r.out << r.err;
  }

  // An identity NAME signed by this PKI's identity CA with openssl ca (explicit dates).
  static void caSigned(const std::string& name, const std::string& start, const std::string& end) {
    const fs::path d = dir() / "identities" / name;
    const fs::path ca = root() / ("ca-" + name);
    fs::create_directories(d);
    fs::create_directories(ca);
    std::ofstream(ca / "index.txt").close();
    std::ofstream(ca / "serial") << "1000\n";
    std::ofstream(ca / "ca.cnf")
        << "[ca]\ndefault_ca=c\n[c]\ndatabase=" << (ca / "index.txt").string()
        << "\nserial=" << (ca / "serial").string() << "\nnew_certs_dir=" << ca.string()
        << "\ndefault_md=sha256\npolicy=p\ndefault_days=365\npreserve=yes\n"
           "[p]\ncommonName=supplied\norganizationName=optional\n";
    const std::string key = (d / "key.pem").string();
    run("openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out " + key);
    run("openssl req -new -key " + key + " -subj /O=pkm/CN=" + name + " -out " +
        (ca / "req.csr").string());
    std::string dates;
    if (!start.empty()) dates = " -startdate " + start + " -enddate " + end;
    run("openssl ca -batch -notext -config " + (ca / "ca.cnf").string() + " -cert " +
        (dir() / "identity_ca.pem").string() + " -keyfile " +
        (dir() / "ca-private" / "identity_ca.key").string() + dates + " -in " +
        (ca / "req.csr").string() + " -out " + (d / "cert.pem").string());
  }
};

// A PKI directory like dir() with one of its documents replaced.
fs::path variant(const std::string& name, const std::function<void(const fs::path&)>& edit) {
  const fs::path v = Pki::root() / name;
  fs::remove_all(v);
  fs::copy(Pki::dir(), v, fs::copy_options::recursive);
  edit(v);
  return v;
}

std::string domainArg() {
  return " --domain " + std::to_string(test::testDomain());
}

// A command line that creates a participant with `security` and identity `who` (the first
// thing it does) and would otherwise wait a little; its exit code and stderr.
test::CommandResult secured(const std::string& dir, const std::string& who,
                            const std::string& verb = "enable --timeout 1") {
  return test::runCommand(kPkm + " " + verb + domainArg() + " --dds-profiles " + PKM_PROFILES +
                          " --security " + dir + " --identity " + who);
}

void expectRefused(const test::CommandResult& r, const std::string& file,
                   const std::string& reason) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), "1") << r.err;
}

TEST(SecurityFiles, BadCredentialsAreOneLineAndExitOne) {
  ASSERT_NO_FATAL_FAILURE(Pki::makeBadIdentities());
  const std::string dir = Pki::dir().string();
  const std::string ids = dir + "/identities/";
  expectRefused(secured(dir, "foreign"), ids + "foreign/cert.pem", "not signed by the identity CA");
  expectRefused(secured(dir, "expired"), ids + "expired/cert.pem", "certificate expired");
  expectRefused(secured(dir, "future"), ids + "future/cert.pem", "certificate not yet valid");
  expectRefused(secured(dir, "nogrant"), dir + "/permissions.p7s", "no grant for subject");
  EXPECT_NE(secured(dir, "nogrant").err.find("CN=nogrant"), std::string::npos);
  expectRefused(secured(dir, "nobody"), ids + "nobody", "no identity 'nobody'");
  expectRefused(secured("/nonexistent-pkm-pki", "operator"), "/nonexistent-pkm-pki",
                "DDS Security directory not found");
  // The permissions document edited after signing (a topic granted to the monitor).
  const fs::path tampered = variant("tampered", [](const fs::path& v) {
    std::ifstream in(v / "permissions.p7s");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    const auto at = s.find("<topic>pkm/operator_command</topic>");
    ASSERT_NE(at, std::string::npos);
    s.replace(at, 35, "<topic>pkm/drive_command</topic>   ");
    std::ofstream(v / "permissions.p7s") << s;
  });
  expectRefused(secured(tampered.string(), "operator"), tampered.string() + "/permissions.p7s",
                "S/MIME signature does not verify against the permissions CA");
  // A governance signed by another permissions CA.
  const fs::path foreign_gov = variant("foreign-governance", [](const fs::path& v) {
    fs::copy_file(Pki::other() / "governance.p7s", v / "governance.p7s",
                  fs::copy_options::overwrite_existing);
  });
  expectRefused(secured(foreign_gov.string(), "operator"), foreign_gov.string() + "/governance.p7s",
                "S/MIME signature does not verify");
  const fs::path no_perm =
      variant("no-permissions", [](const fs::path& v) { fs::remove(v / "permissions.p7s"); });
  expectRefused(secured(no_perm.string(), "operator"), no_perm.string() + "/permissions.p7s",
                "not found");
  // The same check in a service: exit 1, the one line on stderr.
  const auto svc = test::runCommand(std::string(PKM_ESTIMATOR) + " --config " + PKM_RIG_CONFIG +
                                    " --dds-profiles " + PKM_PROFILES + domainArg() +
                                    " --security " + dir + " --identity expired");
  expectRefused(svc, ids + "expired/cert.pem", "certificate expired");
  // And pkm launch refuses before starting anything.
  const auto launch = test::runCommand(kPkm + " launch sim --lockstep" + domainArg() +
                                       " --security " + tampered.string());
  EXPECT_EQ(launch.exit_code, 1) << launch.out << launch.err;
  EXPECT_NE(launch.err.find("permissions.p7s: S/MIME signature does not verify"), std::string::npos)
      << launch.err;
  EXPECT_EQ(launch.out.find("(pid "), std::string::npos) << "no service started: " << launch.out;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The <topic> elements of each <publish> / <subscribe> block of a permissions document.
std::vector<std::vector<std::string>> topicBlocks(const std::string& xml) {
  std::vector<std::vector<std::string>> out;
  for (const std::string tag : {"publish", "subscribe"}) {
    const std::string open = "<" + tag + ">", close = "</" + tag + ">";
    for (auto at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
      const std::string block = xml.substr(at, xml.find(close, at) - at);
      std::vector<std::string> topics;
      for (auto t = block.find("<topic>"); t != std::string::npos;
           t = block.find("<topic>", t + 1)) {
        topics.push_back(block.substr(t + 7, block.find("</topic>", t) - t - 7));
      }
      out.push_back(topics);
    }
  }
  return out;
}

// With --ros2-names the stack's topics are rt/pkm/X (libs/dds ros2TopicName): every grant of
// the generated permissions names each topic under both names, and the governance protects
// both. (The secured demo of SecuredStack.DemoCircleTracksAsUnsecured runs with ROS 2 names.)
TEST(SecurityFiles, EveryGrantCoversTheDdsAndTheRos2Names) {
  const std::vector<std::vector<std::string>> blocks =
      topicBlocks(readText(Pki::dir() / "permissions.xml"));
  ASSERT_GE(blocks.size(), 6u) << "a block per role at least";
  for (const auto& topics : blocks) {
    ASSERT_FALSE(topics.empty());
    for (const std::string& t : topics) {
      const bool ros2 = t.rfind("rt/", 0) == 0;
      const std::string twin = ros2 ? t.substr(3) : dds::ros2TopicName(t);
      EXPECT_EQ(t.rfind(ros2 ? "rt/pkm/" : "pkm/", 0), 0u) << t;
      EXPECT_NE(std::find(topics.begin(), topics.end(), twin), topics.end())
          << t << " granted without " << twin;
    }
  }
  const std::string governance = readText(Pki::dir() / "governance.xml");
  for (const char* expr : {"<topic_expression>pkm/*</topic_expression>",
                           "<topic_expression>rt/pkm/*</topic_expression>"}) {
    const auto at = governance.find(expr);
    ASSERT_NE(at, std::string::npos) << expr;
    const std::string rule = governance.substr(at, governance.find("</topic_rule>", at) - at);
    EXPECT_NE(rule.find("<enable_write_access_control>true<"), std::string::npos) << rule;
    EXPECT_NE(rule.find("<enable_read_access_control>true<"), std::string::npos) << rule;
  }
}

// mayPublish (what a read-only identity's readiness check relies on) says what Fast DDS's
// access control does: for every identity and command or state topic, a writer can be created
// exactly when mayPublish says so, under the DDS and the ROS 2 name.
template <class T>
bool fastDdsLetsWrite(dds::Participant& p, const char* topic, const std::string& profile) {
  try {
    dds::Writer<T> w(p, topic, profile);
    return true;
  } catch (const dds::DdsError&) {
    return false;
  }
}

TEST(SecurityFiles, MayPublishSaysWhatFastDdsAllows) {
  for (const std::string who :
       {"gateway", "estimator", "controller", "supervisor", "operator", "monitor"}) {
    for (const bool ros2 : {false, true}) {
      dds::ParticipantOptions o = test::testParticipant("pkm-security-maypublish");
      o.security_dir = Pki::dir().string();
      o.identity = who;
      o.ros2_names = ros2;
      dds::Participant p(o);
      const auto check = [&](const char* topic, bool fast_dds) {
        EXPECT_EQ(p.mayPublish(topic), fast_dds) << who << " " << p.wireTopicName(topic);
      };
      check(dds::kDriveCommandTopic, fastDdsLetsWrite<msg::DriveCommand>(p, dds::kDriveCommandTopic,
                                                                         "drive_command_writer"));
      check(dds::kOperatorCommandTopic,
            fastDdsLetsWrite<msg::OperatorCommand>(p, dds::kOperatorCommandTopic,
                                                   "operator_command_writer"));
      check(dds::kTrajectoryTopic,
            fastDdsLetsWrite<msg::Trajectory>(p, dds::kTrajectoryTopic, "trajectory_writer"));
      check(dds::kEeStateTopic,
            fastDdsLetsWrite<msg::EndEffectorState>(p, dds::kEeStateTopic, "ee_state_writer"));
      check(dds::kJointStateTopic,
            fastDdsLetsWrite<msg::JointState>(p, dds::kJointStateTopic, "joint_state_writer"));
    }
  }
  // And what the table says, for the two roles the readiness check cares about.
  const auto files = [](const std::string& who) {
    return dds::securityFiles(Pki::dir().string(), who);
  };
  EXPECT_TRUE(dds::mayPublish(files("operator"), "pkm/operator_command"));
  EXPECT_TRUE(dds::mayPublish(files("operator"), "rt/pkm/trajectory"));
  EXPECT_FALSE(dds::mayPublish(files("monitor"), "pkm/operator_command"));
  EXPECT_FALSE(dds::mayPublish(files("monitor"), "pkm/ee_state"));
}

// The demo circle through pkm launch (lock-step, or real time at 1 kHz); its report.
json demo(const std::vector<std::string>& extra, const std::string& name, bool lockstep = true) {
  const fs::path out = Pki::root() / name;
  std::vector<std::string> argv = {kPkm,
                                   "launch",
                                   "sim",
                                   "--demo",
                                   "--out",
                                   out.string(),
                                   "--domain",
                                   std::to_string(test::testDomain()),
                                   "--dds-profiles",
                                   PKM_PROFILES,
                                   "--config",
                                   PKM_RIG_CONFIG};
  if (lockstep) argv.push_back("--lockstep");
  argv.insert(argv.end(), extra.begin(), extra.end());
  test::Child launch(argv);
  const int status = launch.wait(kSafety);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << launch.out() << launch.err();
  // Each process says once at start-up whether it is secured: pkm launch and four services.
  const bool secured = std::find(extra.begin(), extra.end(), "--security") != extra.end();
  const std::string said = secured ? "DDS Security on" : "DDS Security off";
  const std::string& o = launch.out();
  int n = 0;
  for (auto at = o.find(said); at != std::string::npos; at = o.find(said, at + 1)) ++n;
  EXPECT_EQ(n, 5) << o;
  std::ifstream in(out / "report.json");
  if (!in) return json();
  return json::parse(in);
}

// The secured run uses the ROS 2 names (rt/pkm/...) as well: the grants of both names work in
// a real stack at no extra cost (names change no timing; the unsecured run keeps the DDS names).
TEST(SecuredStack, DemoCircleTracksAsUnsecured) {
  const json plain = demo({}, "demo-plain");
  const json secure = demo({"--security", Pki::dir().string(), "--ros2-names"}, "demo-secure");
  ASSERT_TRUE(plain.is_object() && secure.is_object());
  EXPECT_TRUE(secure["passed"].get<bool>()) << secure.dump(2);
  const double a = plain["tracking"]["rms_error_m"].get<double>();
  const double b = secure["tracking"]["rms_error_m"].get<double>();
  RecordProperty("rms_unsecured_m", std::to_string(a));
  RecordProperty("rms_secured_m", std::to_string(b));
  std::printf("demo circle RMS error: unsecured %.4g m, secured %.4g m\n", a, b);
  EXPECT_GT(b, 0.0);
  // Lock-step: every cycle has its command either way (a lost or late sample would show as
  // a larger error); security changes the transport only.
  EXPECT_LT(b, 1.5 * a) << "secured " << b << " m vs unsecured " << a << " m";
}

// Real time at 1 kHz (no lock-step): the secured demo runs the circle and passes the demo's own
// bounds (tracking, late cycles) as the unsecured one does. Its RMS is not compared with the
// unsecured run's: real-time tracking on a shared machine varies several-fold from run to run
// (tests/multihost: 0.13-0.81 mm); the lock-step test above compares like with like.
TEST(SecuredStack, RealTimeDemoCirclePassesAsUnsecured) {
  const json plain = demo({}, "rt-plain", false);
  const json secure = demo({"--security", Pki::dir().string()}, "rt-secure", false);
  ASSERT_TRUE(plain.is_object() && secure.is_object());
  EXPECT_TRUE(plain["passed"].get<bool>()) << plain.dump(2);
  EXPECT_TRUE(secure["passed"].get<bool>()) << secure.dump(2);
  std::printf("real-time demo circle RMS error: unsecured %.4g m, secured %.4g m\n",
              plain["tracking"]["rms_error_m"].get<double>(),
              secure["tracking"]["rms_error_m"].get<double>());
}

// A secured participant of this test with identity `who`.
dds::ParticipantOptions as(const std::string& who) {
  dds::ParticipantOptions o = test::testParticipant("pkm-security-test-" + who);
  o.security_dir = Pki::dir().string();
  o.identity = who;
  return o;
}

template <class T>
bool waitSample(
    dds::Reader<T>& r, T* out, std::chrono::milliseconds timeout,
    const std::function<bool(const T&)>& pred = [](const T&) { return true; }) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    r.wait(50ms);
    T s;
    while (r.take(s)) {
      if (pred(s)) {
        *out = s;
        return true;
      }
    }
  }
  return false;
}

constexpr unsigned kRogueCycle = 900'000'000u;

TEST(SecuredStack, NoCredentialsNoWrongPermissions) {
  test::Child launch({kPkm, "launch", "sim", "--lockstep", "--domain",
                      std::to_string(test::testDomain()), "--dds-profiles", PKM_PROFILES,
                      "--config", PKM_RIG_CONFIG, "--security", Pki::dir().string()});
  ASSERT_TRUE(launch.readUntil("stack up", kSafety)) << launch.out() << launch.err();

  // The monitor reads everything: ee_state, the supervisor's mode, the gateway's counters.
  dds::Participant monitor(as("monitor"));
  dds::Reader<msg::EndEffectorState> ee(monitor, dds::kEeStateTopic, "monitor_reader");
  dds::Reader<msg::SupervisorState> sup(monitor, dds::kSupervisorStateTopic,
                                        "supervisor_state_reader");
  dds::Reader<msg::DriveStatus> drives(monitor, dds::kDriveStatusTopic, "drive_status_reader");
  // Every drive_status sample from now on (deep history), to find a rogue command's rejection.
  dds::Reader<msg::DriveStatus> all_status(monitor, dds::kDriveStatusTopic, "recorder_reader");
  msg::EndEffectorState e;
  ASSERT_TRUE(waitSample(ee, &e, 30s)) << "the monitor identity reads ee_state";
  // The baseline once the stack has settled: the supervisor READY (it leaves INIT when it has
  // seen every peer, which may be after 'stack up'), then the gateway's status after that.
  msg::SupervisorState before;
  ASSERT_TRUE(waitSample<msg::SupervisorState>(
      sup, &before, 30s, [](const auto& s) { return s.mode() == msg::MODE_READY; }));
  msg::DriveStatus status_before;
  ASSERT_TRUE(waitSample(drives, &status_before, 30s));

  // No credentials: pkm enable finds no supervisor; a plain participant sees no pkm endpoint;
  // a raw drive_command / operator_command writer matches no reader. Each waits 3 s for what
  // must not come (discovery matches within a fraction of a second unsecured): all at once.
  const std::string domain = std::to_string(test::testDomain());
  test::Child rogue_enable(
      {kPkm, "enable", "--timeout", "3", "--domain", domain, "--dds-profiles", PKM_PROFILES});
  test::Child live({kPkm, "topics", "--live", "--duration", "3", "--json", "--domain", domain,
                    "--dds-profiles", PKM_PROFILES});
  {
    dds::Participant plain(test::testParticipant("pkm-security-rogue"));
    dds::Writer<msg::DriveCommand> cmd(plain, dds::kDriveCommandTopic,
                                       "drive_command_lockstep_writer");
    dds::Writer<msg::OperatorCommand> op(plain, dds::kOperatorCommandTopic,
                                         "operator_command_writer");
    msg::OperatorCommand enable;
    enable.sequence_number(1);
    enable.action(msg::OPERATOR_ENABLE);
    msg::DriveCommand c;  // cycles no command of the stack has: recognisable in drive_status
    c.joint({0, 1, 2});
    c.torque({50.0, 50.0, 50.0});
    EXPECT_FALSE(cmd.waitForReaders(1, 3s)) << "a raw drive_command writer matched a reader";
    EXPECT_FALSE(op.waitForReaders(1, 100ms));
    for (int i = 0; i < 20; ++i) {
      c.stamp().cycle(kRogueCycle + static_cast<unsigned>(i));
      cmd.write(c);
      op.write(enable);
    }
  }
  const int rogue_status = rogue_enable.wait(kSafety);
  EXPECT_TRUE(WIFEXITED(rogue_status) && WEXITSTATUS(rogue_status) == 1)
      << rogue_enable.out() << rogue_enable.err();
  const int live_status = live.wait(kSafety);
  ASSERT_TRUE(WIFEXITED(live_status) && WEXITSTATUS(live_status) == 0) << live.err();
  // None of the stack's endpoints (the rogue's own unsecured pkm enable and writers may show).
  for (const auto& ep : json::parse(live.out())["endpoints"]) {
    const std::string who = ep["participant"].get<std::string>();
    EXPECT_TRUE(who != "pkm-sim-gateway" && who != "pkm-estimator" && who != "pkm-controller" &&
                who != "pkm-supervisor" && who.rfind("pkm-security-test-", 0) != 0)
        << ep.dump();
  }
  // The wrong identity: the estimator may not write drive_command (the error names it), under
  // the DDS name and under the ROS 2 name rt/pkm/drive_command (--ros2-names) alike.
  for (const bool ros2 : {false, true}) {
    dds::ParticipantOptions o = as("estimator");
    o.ros2_names = ros2;
    dds::Participant estimator(o);
    try {
      dds::Writer<msg::DriveCommand> w(estimator, dds::kDriveCommandTopic,
                                       "drive_command_lockstep_writer");
      ADD_FAILURE() << "the estimator identity created a drive_command writer"
                    << (ros2 ? " (ROS 2 names)" : "");
    } catch (const dds::DdsError& err) {
      EXPECT_NE(std::string(err.what()).find("pkm/drive_command"), std::string::npos) << err.what();
      EXPECT_NE(std::string(err.what()).find("'estimator'"), std::string::npos) << err.what();
    }
  }
  // The monitor cannot enable (no operator_command writer for it); exit 1 naming the topic.
  const auto monitor_enable = secured(Pki::dir().string(), "monitor", "enable --timeout 3");
  EXPECT_EQ(monitor_enable.exit_code, 1) << monitor_enable.err;
  EXPECT_NE(monitor_enable.err.find("may not publish pkm/operator_command"), std::string::npos)
      << monitor_enable.err;

  // Nothing changed: the supervisor's mode and the gateway's counters and drive states.
  msg::SupervisorState after;
  ASSERT_TRUE(waitSample(sup, &after, 10s));
  EXPECT_EQ(after.mode(), before.mode()) << after.reason().c_str();
  // drive_status comes on change (every rejection is one) and at 10 Hz: none of its samples
  // names a rogue command's cycle. (Not the rejection count: on a loaded machine a lock-step
  // cycle delayed beyond the gateway's timeout has the controller's late command rejected.)
  msg::DriveStatus status_after;
  ASSERT_TRUE(waitSample(drives, &status_after, 10s));
  int seen = 0;
  for (msg::DriveStatus d; all_status.take(d); ++seen) {
    EXPECT_FALSE(d.last_rejected_command_cycle() >= kRogueCycle &&
                 d.last_rejected_command_cycle() < kRogueCycle + 20u)
        << "a rogue drive_command reached the gateway: " << d.last_rejection().c_str();
  }
  EXPECT_GT(seen, 0);
  EXPECT_EQ(status_after.watchdog_trips(), status_before.watchdog_trips());
  EXPECT_EQ(status_after.state(), status_before.state());

  // An operator can.
  const auto op_enable = secured(Pki::dir().string(), "operator", "enable --timeout 10 --json");
  EXPECT_EQ(op_enable.exit_code, 0) << op_enable.out << op_enable.err;
  kill(launch.pid(), SIGINT);
  const int st = launch.wait(kSafety);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << launch.out() << launch.err();
}

// --- Fast DDS 2.9.1, DDS Security and a Discovery Server ---------------------------------------
// What deploy/security/README.md says, checked on the Fast DDS this stack links: two raw Fast
// DDS participants (an ee_state writer and reader) match through a Discovery Server unsecured,
// and match secured (estimator and monitor identities) over unicast initial peers, but do not
// match secured through the same server: a secured client of Fast DDS 2.9.1 refuses the
// unsecured server's builtin endpoints, and a secured server has a GUID prefix derived from its
// certificate instead of server 0's well-known one, so no client finds it (secure Discovery
// Servers came with Fast DDS 2.10). If a newer Fast DDS makes the third case match, this test
// fails and pkm's refusal of --discovery-server with --security (below) can be lifted.
namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

class RawProbe {
 public:
  // identity "": unsecured. server_port 0: the profile's discovery; else a CLIENT of server 0
  // at 127.0.0.1:server_port.
  RawProbe(const std::string& profile, const std::string& identity, int server_port, bool writer) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    EXPECT_EQ(f->load_XML_profiles_file(PKM_PROFILES),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
    fdds::DomainParticipantQos qos;
    EXPECT_EQ(f->get_participant_qos_from_profile(profile, qos),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
    if (server_port > 0) {
      auto& config = qos.wire_protocol().builtin.discovery_config;
      config.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
      frtps::RemoteServerAttributes server;
      frtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
      frtps::Locator_t l;
      l.kind = LOCATOR_KIND_UDPv4;
      frtps::IPLocator::setIPv4(l, "127.0.0.1");
      l.port = static_cast<std::uint32_t>(server_port);
      server.metatrafficUnicastLocatorList.push_back(l);
      config.m_DiscoveryServers.push_back(server);
    }
    if (!identity.empty()) {
      const auto files = dds::securityFiles(Pki::dir().string(), identity);
      auto& p = qos.properties().properties();
      auto uri = [](const std::string& file) { return "file://" + file; };
      p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
      p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
      p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.certificate));
      p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
      p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
      p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                     uri(files.permissions_ca));
      p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
      p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                     uri(files.permissions));
      p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    }
    participant_ = f->create_participant(static_cast<fdds::DomainId_t>(test::testDomain()), qos);
    if (participant_ == nullptr) return;
    fdds::TypeSupport type(new msg::EndEffectorStatePubSubType());
    type.register_type(participant_);
    topic_ =
        participant_->create_topic("pkm/ee_state", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic_ == nullptr) return;
    if (writer) {
      auto* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
      writer_ = pub->create_datawriter(topic_, fdds::DATAWRITER_QOS_DEFAULT);
    } else {
      auto* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
      reader_ = sub->create_datareader(topic_, fdds::DATAREADER_QOS_DEFAULT);
    }
  }
  ~RawProbe() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  RawProbe(const RawProbe&) = delete;
  RawProbe& operator=(const RawProbe&) = delete;
  bool ready() const { return writer_ != nullptr || reader_ != nullptr; }
  int matched() const {
    if (writer_ != nullptr) {
      fdds::PublicationMatchedStatus st;
      writer_->get_publication_matched_status(st);
      return st.current_count;
    }
    fdds::SubscriptionMatchedStatus st;
    if (reader_ != nullptr) reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* topic_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

// Whether both probes see each other within `timeout` (discovery matches within a fraction
// of a second here when it works at all).
bool matchWithin(const RawProbe& a, const RawProbe& b, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (a.matched() > 0 && b.matched() > 0) return true;
    std::this_thread::sleep_for(50ms);  // polling a status with a deadline, not a synchronisation
  }
  return false;
}

TEST(SecuredDiscovery, FastDds291SecuredClientsOfADiscoveryServerDiscoverNothing) {
  const int port = 30000 + static_cast<int>(getpid() % 20000);
  test::Child server({"/usr/bin/env", "fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p",
                      std::to_string(port)});
  ASSERT_TRUE(server.readUntil("Server is running", kSafety)) << server.out() << server.err();
  {
    RawProbe w("pkm_participant", "", port, true);
    RawProbe r("pkm_participant", "", port, false);
    ASSERT_TRUE(w.ready() && r.ready());
    EXPECT_TRUE(matchWithin(w, r, 20s)) << "unsecured clients of the server do not match";
  }
  {
    RawProbe w("pkm_participant_secured", "estimator", 0, true);
    RawProbe r("pkm_participant_secured", "monitor", 0, false);
    ASSERT_TRUE(w.ready() && r.ready());
    EXPECT_TRUE(matchWithin(w, r, 20s)) << "secured participants over unicast peers do not match";
  }
  {
    RawProbe w("pkm_participant", "estimator", port, true);
    RawProbe r("pkm_participant", "monitor", port, false);
    ASSERT_TRUE(w.ready() && r.ready());
    EXPECT_FALSE(matchWithin(w, r, 5s))
        << "secured clients matched through an unsecured Discovery Server: this Fast DDS can do "
           "what 2.9.1 cannot (lift the refusal in libs/dds applyDiscovery)";
  }
  kill(server.pid(), SIGINT);
  server.wait(kSafety);
}

// pkm refuses the combination with one line and exit 1 (a service and the command line alike),
// naming the option or variable, never a silent hang.
TEST(SecuredDiscovery, ADiscoveryServerWithSecurityIsOneLineAndExitOne) {
  const auto cli = secured(Pki::dir().string(), "operator",
                           "status --wait-ready --timeout 1 --discovery-server 127.0.0.1:11811");
  EXPECT_EQ(cli.exit_code, 1) << cli.err;
  EXPECT_EQ(lines(cli.err), "1") << cli.err;
  EXPECT_NE(cli.err.find("--discovery-server with DDS Security"), std::string::npos) << cli.err;
  EXPECT_NE(cli.err.find("no secure Discovery Server"), std::string::npos) << cli.err;
  const auto service =
      test::runCommand("PKM_DISCOVERY_SERVER=127.0.0.1:11811 " + std::string(PKM_ESTIMATOR) +
                       " --config " + PKM_RIG_CONFIG + domainArg() + " --dds-profiles " +
                       PKM_PROFILES + " --security " + Pki::dir().string());
  EXPECT_EQ(service.exit_code, 1) << service.err;
  EXPECT_EQ(lines(service.err), "1") << service.err;
  EXPECT_NE(service.err.find("PKM_DISCOVERY_SERVER with DDS Security"), std::string::npos)
      << service.err;
}

// pkm-estimator on this test's domain with the repository's profiles and rig, then `extra`.
std::vector<std::string> estimatorArgv(const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {
      PKM_ESTIMATOR,    "--config",  PKM_RIG_CONFIG, "--domain", std::to_string(test::testDomain()),
      "--dds-profiles", PKM_PROFILES};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// A site profile that discovers over multicast brings Fast DDS 2.9.1's handshake race back:
// the service says so once at start-up, in its security line; the secured default does not.
TEST(SecuredDiscovery, AMulticastProfileWithSecurityIsWarnedAboutAtStartUp) {
  const std::string warning = "discovers over multicast with DDS Security";
  for (const std::string profile : {"pkm_participant", ""}) {
    std::vector<std::string> argv = estimatorArgv({"--security", Pki::dir().string()});
    if (!profile.empty()) argv.insert(argv.end(), {"--dds-participant", profile});
    test::Child estimator(argv);
    ASSERT_TRUE(estimator.readUntil("DDS Security on", kSafety))
        << estimator.out() << estimator.err();
    // The rest of that line (one spdlog line; the pipe may deliver it in pieces).
    const auto lineDone = [&] {
      const std::string all = estimator.out() + estimator.err();
      return all.find('\n', all.find("DDS Security on")) != std::string::npos;
    };
    for (int i = 0; i < 50 && !lineDone(); ++i) estimator.pumpFor(100ms);
    const std::string said = estimator.out() + estimator.err();
    if (profile.empty()) {
      EXPECT_EQ(said.find(warning), std::string::npos) << said;
    } else {
      EXPECT_NE(said.find("warning: participant profile 'pkm_participant' " + warning),
                std::string::npos)
          << said;
    }
    kill(estimator.pid(), SIGINT);
    estimator.wait(kSafety);
  }
}

// (tid, policy, rt_priority) of every thread of `pid`, from /proc/PID/task/TID/stat (fields 41
// and 40, counted after the command name's closing parenthesis).
struct ThreadSched {
  int tid, policy, rt_priority;
};
std::vector<ThreadSched> threadsOf(pid_t pid) {
  std::vector<ThreadSched> out;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    const std::string stat = readText(e.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream in(stat.substr(close + 2));  // field 3 on
    std::vector<std::string> f{"", "", ""};         // fields 1-3 by number
    for (std::string x; in >> x;) f.push_back(x);
    if (f.size() <= 41) continue;
    out.push_back({std::stoi(e.path().filename().string()), std::stoi(f[41]), std::stoi(f[40])});
  }
  return out;
}

// A secured service that may run on one CPU only runs every thread, its Fast DDS threads
// included, at its one SCHED_FIFO priority (svc::applyRealtime: the OpenSSL livelock); the
// same service unsecured keeps its DDS threads one below. Read from the kernel, in the real
// service with its real participant.
TEST(SecuredRealtime, OnOneCpuEveryThreadOfASecuredServiceRunsAtItsPriority) {
  if (!test::chrtGranted()) GTEST_SKIP() << "chrt -f 80 is refused here: no SCHED_FIFO to read";
  const std::string cpu = std::to_string(process::allowedCpus().back());
  for (const bool secured : {true, false}) {
    std::vector<std::string> argv = estimatorArgv({"--cpus", cpu, "--rt-priority", "80"});
    if (secured) argv.insert(argv.end(), {"--security", Pki::dir().string()});
    test::Child estimator(argv);
    ASSERT_TRUE(estimator.readUntil("pkm-estimator: running", kSafety))
        << estimator.out() << estimator.err();
    const std::string said = estimator.out() + estimator.err();
    EXPECT_NE(said.find(secured ? "SCHED_FIFO priority 80 for every thread, its DDS threads alike "
                                  "(secured, on one CPU)"
                                : "SCHED_FIFO priority 80 (its DDS threads 79)"),
              std::string::npos)
        << said;
    const std::vector<ThreadSched> threads = threadsOf(estimator.pid());
    EXPECT_GE(threads.size(), 3u) << "the cycle and its participant's threads";
    int below = 0;  // threads at 79
    for (const ThreadSched& t : threads) {
      EXPECT_EQ(t.policy, SCHED_FIFO) << "thread " << t.tid;
      if (secured) {
        EXPECT_EQ(t.rt_priority, 80) << "secured, thread " << t.tid;
      }
      EXPECT_LE(t.rt_priority, 80) << "thread " << t.tid;
      below += t.rt_priority == 79 ? 1 : 0;
    }
    // Unsecured: the participant's threads, made before the cycle was lifted, stay at 79.
    if (!secured) {
      EXPECT_GE(below, 2) << "unsecured: its DDS threads one below";
    }
    kill(estimator.pid(), SIGINT);
    estimator.wait(kSafety);
  }
}

}  // namespace
}  // namespace pkm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new pkm::Pki);
  return RUN_ALL_TESTS();
}
