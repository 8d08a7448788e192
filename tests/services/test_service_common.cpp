// The pieces every service shares (services/common): argument parsing, real-time scheduling,
// the gateway's command guard and watchdog, and the latency histogram.

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "gateway_safety.hpp"
#include "lose_realtime.hpp"
#include "operator_gate.hpp"
#include "pkm/dds/convert.hpp"
#include "pkm/process/cpus.hpp"
#include "proc_status.hpp"
#include "service_main.hpp"

namespace {

using namespace pkm;
using namespace pkm::svc;

ServiceArgs parse(std::vector<std::string> words, const std::set<std::string>& extra = {}) {
  words.insert(words.begin(), "pkm-test");
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return parseServiceArgs(static_cast<int>(argv.size()), argv.data(), extra);
}

std::string parseError(std::vector<std::string> words) {
  try {
    parse(std::move(words));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ServiceArgs, ParsesTheCommonOptions) {
  const ServiceArgs a = parse({"--config", "rig.yaml", "--domain", "7", "--lockstep", "--cycles",
                               "12", "--rt-priority", "80", "--mode", "kinematic", "--dds-profiles",
                               "p.xml", "--dds-participant", "pkm_participant_shm"},
                              {"mode"});
  EXPECT_EQ(a.config, "rig.yaml");
  EXPECT_EQ(a.dds_profiles, "p.xml");
  EXPECT_EQ(a.dds_participant, "pkm_participant_shm");
  const dds::ParticipantOptions o = participantOptions(a, "node");
  EXPECT_EQ(o.participant_profile, "pkm_participant_shm");
  EXPECT_EQ(o.profiles_file, "p.xml");
  EXPECT_EQ(o.domain, 7);
  EXPECT_TRUE(parse({"--config", "x"}).dds_participant.empty());  // the DDS layer's default
  EXPECT_EQ(a.domain, 7);
  EXPECT_TRUE(a.lockstep);
  EXPECT_EQ(a.cycles, 12);
  EXPECT_EQ(a.rt_priority, 80);
  EXPECT_EQ(a.extra.at("mode"), "kinematic");
  EXPECT_EQ(parse({"--config", "x"}).rt_priority, 0);
}

TEST(ServiceArgs, RejectsBadValuesWithTheOptionName) {
  EXPECT_NE(parseError({}).find("--config"), std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--rt-priority", "100"}).find("--rt-priority"),
            std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--rt-priority", "-1"}).find("--rt-priority"),
            std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--rt-priority", "9x"}).find("--rt-priority"),
            std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--rt-priority"}).find("needs a value"),
            std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--domain", "233"}).find("--domain"), std::string::npos);
  EXPECT_NE(parseError({"--config", "x", "--bogus"}).find("--bogus"), std::string::npos);
  EXPECT_EQ(parseError({"--config", "x", "stray"}), "unexpected argument 'stray'");
  EXPECT_EQ(parseError({"--config", "x", "--domain", "abc"}),
            "--domain: 'abc' is not a domain id 0..232");
  EXPECT_EQ(parseError({"--config", "x", "--domain"}), "option --domain needs a value");
  EXPECT_EQ(parseError({"--domain", "3"}), "missing required option --config FILE");
}

// --cpus: a CPU list this process may use, checked when parsed; applied by applyCpus() to the
// calling thread and every thread made after it (here on a thread of its own, so that the
// test runner keeps every CPU), as the kernel's Cpus_allowed_list says.
TEST(ServiceArgs, CpusIsAUsableCpuListAppliedToEveryLaterThread) {
  const std::vector<int> allowed = process::allowedCpus();
  ASSERT_FALSE(allowed.empty());
  const std::string last = std::to_string(allowed.back());
  EXPECT_TRUE(parse({"--config", "x"}).cpus.empty());
  EXPECT_EQ(parse({"--config", "x", "--cpus", last}).cpus, std::vector<int>{allowed.back()});
  EXPECT_EQ(parseError({"--config", "x", "--cpus", "1-x"}),
            "--cpus: '1-x' is not a CPU list ('1-x' is not a CPU number or range N-M)");
  const std::string beyond = std::to_string(allowed.back() + 1);
  EXPECT_EQ(parseError({"--config", "x", "--cpus", beyond}),
            "--cpus: '" + beyond + "' is not a CPU list this process may use (CPU " + beyond +
                " is not one of " + process::formatCpuList(allowed) + ")");
  EXPECT_EQ(applyCpus({}), "");  // nothing asked, nothing done
  std::string line, mine, later;
  std::thread([&] {
    line = applyCpus({allowed.back()});
    mine = test::cpusAllowedList("/proc/thread-self/status");
    std::thread([&] { later = test::cpusAllowedList("/proc/thread-self/status"); }).join();
  }).join();
  EXPECT_EQ(line, "CPUs " + last + " (every thread)");
  EXPECT_EQ(mine, last);
  EXPECT_EQ(later, last);
  EXPECT_THROW(applyCpus({allowed.back() + 1}), std::runtime_error);
}

TEST(ServiceArgs, TheLastOfARepeatedOptionWinsAndExtrasAreOnlyThoseGiven) {
  const ServiceArgs a = parse({"--config", "a", "--cycles", "5", "--config", "b", "--cycles", "6"},
                              {"mode", "transport"});
  EXPECT_EQ(a.config, "b");
  EXPECT_EQ(a.cycles, 6);
  EXPECT_EQ(a.extra.count("mode"), 0u) << "an extra option not given is absent, not empty";
  EXPECT_EQ(parse({"--config", "a", "--mode", "pd"}, {"mode"}).extra.at("mode"), "pd");
}

TEST(ServiceArgs, DiscoveryServerGoesToTheParticipantAsAClient) {
  const ServiceArgs a = parse({"--config", "x", "--discovery-server",
                               "169.254.1.2:11811;"
                               "169.254.1.3:11812"});
  EXPECT_EQ(a.discovery_servers, "169.254.1.2:11811;169.254.1.3:11812");
  const dds::ParticipantOptions o = participantOptions(a, "node");
  EXPECT_EQ(o.discovery_servers, a.discovery_servers);
  EXPECT_EQ(o.discovery_role, dds::DiscoveryRole::kClient);
  EXPECT_TRUE(parse({"--config", "x"}).discovery_servers.empty());  // the DDS layer's default
  const std::string e = parseError({"--config", "x", "--discovery-server", "1.2.3.4:x"});
  EXPECT_NE(e.find("--discovery-server"), std::string::npos) << e;
  EXPECT_NE(parseError({"--config", "x", "--discovery-server"}).find("needs a value"),
            std::string::npos);
}

TEST(ServiceArgs, Ros2NamesAndStatisticsGoToTheParticipant) {
  const ServiceArgs a = parse({"--config", "x", "--ros2-names", "--dds-statistics"});
  const dds::ParticipantOptions o = participantOptions(a, "node");
  EXPECT_TRUE(o.ros2_names);
  EXPECT_TRUE(o.statistics);
  const dds::ParticipantOptions d = participantOptions(parse({"--config", "x"}), "node");
  EXPECT_FALSE(d.ros2_names);  // the DDS layer's default ($PKM_ROS2_NAMES, else off)
  EXPECT_FALSE(d.statistics);
}

TEST(Realtime, PriorityZeroChangesNothing) {
  const int before = sched_getscheduler(0);
  const RealtimeResult r = applyRealtime(0);
  EXPECT_FALSE(r.requested);
  EXPECT_EQ(sched_getscheduler(0), before);
}

// What a child process saw after applyRealtime(priority, every_thread_alike): its own policy
// and priority, a thread's made then (as a participant's are), and its own after enterCycle().
// In a child, so that the test runner keeps its scheduling.
struct SeenInChild {
  bool requested = false, granted = false;
  int policy = -1, priority = -1, inherited = -1, cycle = -1;
  char message[200] = {};
};

SeenInChild realtimeInChild(int priority, bool every_thread_alike, bool refused = false) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t child = fork();
  if (child == 0) {
    SeenInChild seen;
    if (refused && !test::loseRealtime()) _exit(1);
    const RealtimeResult r = applyRealtime(priority, every_thread_alike);
    seen.requested = r.requested;
    seen.granted = r.granted;
    seen.policy = sched_getscheduler(0);
    sched_param sp{};
    sched_getparam(0, &sp);
    seen.priority = sp.sched_priority;
    std::thread([&] {
      sched_param t{};
      sched_getparam(0, &t);
      seen.inherited = t.sched_priority;
    }).join();
    enterCycle();
    sched_getparam(0, &sp);
    seen.cycle = sp.sched_priority;
    std::snprintf(seen.message, sizeof seen.message, "%s", r.message.c_str());
    const ssize_t w = write(fds[1], &seen, sizeof seen);
    _exit(w == static_cast<ssize_t>(sizeof seen) ? 0 : 1);
  }
  close(fds[1]);
  SeenInChild seen;
  if (child < 0 || read(fds[0], &seen, sizeof seen) != static_cast<ssize_t>(sizeof seen)) {
    seen = {};
  }
  close(fds[0]);
  if (child > 0) waitpid(child, nullptr, 0);
  return seen;
}

// Whether the kernel grants SCHED_FIFO depends on the machine (root / CAP_SYS_NICE); what
// must hold either way is that the result says what is really in force: granted, the DDS
// threads' priority `dds`, the cycle's 10, and `said` in the message.
void expectInForce(const SeenInChild& s, int dds, const std::string& said) {
  ASSERT_TRUE(s.requested) << "the child reported nothing";
  EXPECT_EQ(s.granted, s.policy == SCHED_FIFO) << s.message;
  if (s.granted) {
    EXPECT_EQ(s.priority, dds);
    EXPECT_EQ(s.inherited, dds);
    EXPECT_EQ(s.cycle, 10);
  }
  EXPECT_NE(std::string(s.message).find(s.granted ? said : "refused"), std::string::npos)
      << s.message;
}

// The threads made after applyRealtime (a participant's) inherit priority 9; enterCycle()
// lifts the cycle's to 10 above them.
TEST(Realtime, ReportsWhatIsInForce) {
  expectInForce(realtimeInChild(10, false), 9, "SCHED_FIFO priority 10 (its DDS threads 9)");
}

// Refused (no CAP_SYS_NICE, no RLIMIT_RTPRIO): normal scheduling for every thread, said in the
// words `pkm launch` uses, naming the priority the cycle asked for.
TEST(Realtime, RefusedSaysSoAndLeavesNormalScheduling) {
  for (const bool alike : {false, true}) {
    const SeenInChild s = realtimeInChild(10, alike, true);
    ASSERT_TRUE(s.requested) << "the child could not lose real-time scheduling";
    EXPECT_FALSE(s.granted);
    EXPECT_EQ(s.policy, SCHED_OTHER);
    EXPECT_EQ(s.cycle, 0) << "enterCycle() lifted the cycle after a refusal";
    EXPECT_EQ(s.inherited, 0);
    EXPECT_NE(std::string(s.message).find("real-time: SCHED_FIFO priority 10 refused (Operation "
                                          "not permitted); running with normal scheduling"),
              std::string::npos)
        << s.message;
  }
}

// Secured and on one CPU, every thread of a service runs at the one priority: the case of the
// secured gateway whose cycle spun on an OpenSSL lock its own receive thread held below it.
TEST(Realtime, EveryThreadAlikeOnlyWhenSecuredOnOneCpu) {
  ServiceArgs a;
  EXPECT_FALSE(everyThreadAlike(a, {1})) << "unsecured";
  a.security = "/etc/pkm/pki";
  EXPECT_TRUE(everyThreadAlike(a, {1}));
  EXPECT_FALSE(everyThreadAlike(a, {0, 1})) << "two CPUs: the receive thread runs on the other";
}

// With every thread alike the participant's threads inherit the cycle's own priority and
// enterCycle() changes nothing.
TEST(Realtime, EveryThreadAlikeGivesTheDdsThreadsTheCyclesPriority) {
  expectInForce(realtimeInChild(10, true), 10,
                "SCHED_FIFO priority 10 for every thread, its DDS threads alike");
}

SafetyLimits limits() {
  SafetyLimits l;
  l.num_drives = 3;
  l.joint = {0, 1, 2};
  l.torque_limit = {2.0, 2.0, 1.0};
  l.reject_factor = 2.0;
  l.stale_cycles = 2;
  l.watchdog_cycles = 5;
  return l;
}

msg::DriveCommand command(std::uint64_t cycle, std::vector<double> tau,
                          std::vector<std::int32_t> joints = {0, 1, 2}) {
  msg::DriveCommand c;
  c.stamp().cycle(cycle);
  c.joint(joints);
  c.torque(tau);
  return c;
}

TEST(CommandGuard, AcceptsAndClampsAWellFormedCommand) {
  CommandGuard g(limits());
  kin::ActuatorVector tau;
  bool clamped = true;
  ASSERT_EQ(g.check(dds::driveCommand(command(10, {0.5, -1.0, 0.25})), 10, tau, clamped),
            CommandVerdict::kAccepted);
  EXPECT_FALSE(clamped);
  EXPECT_DOUBLE_EQ(tau(1), -1.0);
  ASSERT_EQ(g.check(dds::driveCommand(command(11, {3.0, -3.9, 0.5})), 11, tau, clamped),
            CommandVerdict::kAccepted);
  EXPECT_TRUE(clamped);
  EXPECT_DOUBLE_EQ(tau(0), 2.0);
  EXPECT_DOUBLE_EQ(tau(1), -2.0);
  EXPECT_DOUBLE_EQ(tau(2), 0.5);
  EXPECT_EQ(g.rejected(), 0u);
}

TEST(CommandGuard, SaysWhyACommandWasRejectedInWords) {
  EXPECT_EQ(describeRejection("stale", 2184, 2186), "stale: command for cycle 2184 at cycle 2186");
  CommandGuard g(limits());
  kin::ActuatorVector tau;
  bool clamped = false;
  const std::pair<msg::DriveCommand, const char*> cases[] = {
      {command(2184, {0, 0, 0}), "stale: command for cycle 2184 at cycle 2186"},
      {command(2190, {0, 0, 0}), "from the future: command for cycle 2190 at cycle 2186"},
      {command(2186, {0, 0, 5.0}),
       "torque far above the limit: command for cycle 2186 at cycle 2186"},
      {command(2186, {0, 0}), "wrong size: command for cycle 2186 at cycle 2186"},
  };
  for (const auto& [cmd, words] : cases) {
    ASSERT_NE(g.check(dds::driveCommand(cmd), 2186, tau, clamped), CommandVerdict::kAccepted)
        << words;
    const Rejection& r = g.lastRejection();
    EXPECT_EQ(describeRejection(toString(r.verdict), r.command_cycle, r.at_cycle), words);
  }
}

// The warning as it reaches the log (the logger thread composes it).
TEST(CommandGuard, RejectionWarningInTheLogSaysWhy) {
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", sink));
  {
    EventLog log("sim-gateway");
    CommandGuard g(limits());
    kin::ActuatorVector tau;
    bool clamped = false;
    ASSERT_EQ(g.check(dds::driveCommand(command(2184, {0, 0, 0})), 2186, tau, clamped),
              CommandVerdict::kStale);
    logRejection(log, g.lastRejection());
    log.push(Level::kWarn, "watchdog: quick stop", 2187);
  }  // the destructor drains the ring
  spdlog::set_default_logger(previous);
  const std::string text = out.str();
  EXPECT_NE(text.find("sim-gateway: cycle 2186: drive_command rejected: stale: command for cycle "
                      "2184 at cycle 2186\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("sim-gateway: cycle 2187: watchdog: quick stop (0, 0)"), std::string::npos)
      << text;
}

TEST(CommandGuard, RejectsEachKindOfBadCommandAndCountsIt) {
  CommandGuard g(limits());
  kin::ActuatorVector tau;
  tau.setConstant(3, 7.0);
  bool clamped = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(g.check(dds::driveCommand(command(10, {0, 0})), 10, tau, clamped),
            CommandVerdict::kWrongSize);
  EXPECT_EQ(g.check(dds::driveCommand(command(10, {0, 0, 0}, {0, 2, 1})), 10, tau, clamped),
            CommandVerdict::kWrongJoints);
  EXPECT_EQ(g.check(dds::driveCommand(command(10, {0, nan, 0})), 10, tau, clamped),
            CommandVerdict::kNonFinite);
  EXPECT_EQ(g.check(dds::driveCommand(command(10, {0, 0, -inf})), 10, tau, clamped),
            CommandVerdict::kNonFinite);
  EXPECT_EQ(g.check(dds::driveCommand(command(10, {0, 0, 2.01})), 10, tau, clamped),
            CommandVerdict::kHostile);
  EXPECT_EQ(g.check(dds::driveCommand(command(11, {0, 0, 0})), 10, tau, clamped),
            CommandVerdict::kFuture);
  EXPECT_EQ(g.check(dds::driveCommand(command(8, {0, 0, 0})), 10, tau, clamped),
            CommandVerdict::kStale);
  EXPECT_EQ(g.rejected(), 7u);
  EXPECT_EQ(g.rejectedBy()[static_cast<std::size_t>(CommandVerdict::kNonFinite)], 2u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(tau(k), 7.0) << "a rejected command wrote torque";
  // One cycle old is still fresh; the same cycle twice is a repeat.
  EXPECT_EQ(g.check(dds::driveCommand(command(9, {0, 0, 0})), 10, tau, clamped),
            CommandVerdict::kAccepted);
  EXPECT_EQ(g.check(dds::driveCommand(command(9, {0, 0, 0})), 10, tau, clamped),
            CommandVerdict::kRepeated);
  EXPECT_EQ(g.check(dds::driveCommand(command(8, {0, 0, 0})), 9, tau, clamped),
            CommandVerdict::kRepeated);
}

TEST(CommandGuard, WatchdogTripsAfterTheConfiguredCyclesAndCountsTrips) {
  CommandGuard g(limits());
  EXPECT_TRUE(g.tripped()) << "no command yet: zero torque";
  EXPECT_FALSE(g.tickWatchdog(true));
  for (int k = 1; k < 5; ++k) EXPECT_FALSE(g.tickWatchdog(false)) << "miss " << k;
  EXPECT_TRUE(g.tickWatchdog(false)) << "the fifth miss in a row trips";
  EXPECT_TRUE(g.tickWatchdog(false));
  EXPECT_EQ(g.trips(), 1u);
  EXPECT_FALSE(g.tickWatchdog(true));
  for (int k = 1; k < 5; ++k) g.tickWatchdog(false);
  EXPECT_FALSE(g.tripped()) << "four misses are tolerated";
  EXPECT_FALSE(g.tickWatchdog(true));
  g.resetWatchdog();
  EXPECT_TRUE(g.tripped());
  EXPECT_EQ(g.trips(), 1u);
}

TEST(LatencyHistogram, PercentilesMatchASortedSample) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> d(5.5, 0.6);  // ~250 us median, a long tail
  LatencyHistogram h;
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) {
    const double x = std::min(d(rng), 19999.0);
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double p : {50.0, 90.0, 99.0, 99.9}) {
    const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * v.size()));
    EXPECT_DOUBLE_EQ(h.percentile(p), std::floor(v[rank - 1]) + 1.0) << "p" << p;
  }
  EXPECT_DOUBLE_EQ(h.max(), v.back());
  EXPECT_EQ(h.count(), v.size());
  LatencyHistogram empty;
  EXPECT_EQ(empty.percentile(50), 0.0);
}

TEST(LoopLatency, CountsEachCycleOnceAndLateCommandsAtTheirRealLatency) {
  LoopLatency l;
  l.published(1, 1'000'000);
  l.received(1, 1'300'000);  // 300 us
  l.received(1, 1'400'000);  // a second command of cycle 1: not counted again
  l.published(2, 2'000'000);
  l.published(3, 3'000'000);
  l.received(2, 3'200'000);  // cycle 2 answered after cycle 3 began: 1 200 us
  l.received(3, 3'100'000);  // 100 us
  l.received(7, 3'500'000);  // never published: ignored
  EXPECT_EQ(l.histogram().count(), 3u);
  EXPECT_DOUBLE_EQ(l.histogram().max(), 1200.0);
  EXPECT_DOUBLE_EQ(l.histogram().percentile(50), 301.0);
  for (std::uint64_t c = 4; c < 4 + LoopLatency::kWindow; ++c) l.published(c, 4'000'000);
  l.received(3, 9'000'000);  // the slot was reused: too old to count
  EXPECT_EQ(l.histogram().count(), 3u);
}

// The gate takes the samples as the gateway converts them off the wire (libs/dds/convert).
OperatorCommandSample op(std::uint64_t seq, msg::OperatorAction a, std::int32_t joint = -1) {
  msg::OperatorCommand c;
  c.sequence_number(seq);
  c.action(a);
  c.joint(joint);
  return dds::operatorCommand(c);
}

Mode supervisor(msg::Mode m) {
  msg::SupervisorState s;
  s.mode(m);
  return dds::supervisorSample(s).mode;
}

using O = OperatorGate::Outcome;

TEST(OperatorGate, EnableEstopResetAndRepeats) {
  OperatorGate g(3, limits().joint);
  EXPECT_FALSE(g.enabled());
  EXPECT_EQ(g.onOperator(op(1, msg::OPERATOR_ENABLE)), O::kApplied);
  EXPECT_TRUE(g.enabled());
  EXPECT_EQ(g.onOperator(op(1, msg::OPERATOR_ESTOP)), O::kRepeat) << "same sequence number";
  EXPECT_TRUE(g.enabled());
  EXPECT_EQ(g.onOperator(op(2, msg::OPERATOR_ESTOP)), O::kApplied);
  EXPECT_TRUE(g.estop());
  EXPECT_FALSE(g.enabled());
  EXPECT_EQ(g.onOperator(op(3, msg::OPERATOR_ENABLE)), O::kApplied);
  EXPECT_FALSE(g.enabled()) << "enable is ignored while ESTOP is latched";
  EXPECT_EQ(g.onOperator(op(4, msg::OPERATOR_RESET)), O::kReset);
  EXPECT_FALSE(g.estop());
  EXPECT_FALSE(g.enabled()) << "reset does not enable";
  EXPECT_EQ(g.onOperator(op(5, msg::OPERATOR_ENABLE)), O::kApplied);
  EXPECT_TRUE(g.enabled());
  EXPECT_EQ(g.onOperator(op(6, msg::OPERATOR_DISABLE)), O::kApplied);
  EXPECT_FALSE(g.enabled());
  EXPECT_EQ(g.rejected(), 0u);
}

TEST(OperatorGate, RejectsOutOfRangeActionsAndUnknownJoints) {
  OperatorGate g(3, limits().joint);
  EXPECT_EQ(g.onOperator(op(1, static_cast<msg::OperatorAction>(42))), O::kRejected);
  EXPECT_EQ(g.onOperator(op(2, msg::OPERATOR_MARK_FAULTED, 7)), O::kRejected);
  EXPECT_EQ(g.rejected(), 2u);
  EXPECT_EQ(g.onOperator(op(3, msg::OPERATOR_MARK_FAULTED, 1)), O::kApplied);
  EXPECT_FALSE(g.faulted(0));
  EXPECT_TRUE(g.faulted(1));
  EXPECT_EQ(g.onOperator(op(4, msg::OPERATOR_CLEAR_FAULTED, 1)), O::kApplied);
  EXPECT_FALSE(g.faulted(1));
}

TEST(OperatorGate, SupervisorEstopLatchesOnItsTransitionOnly) {
  OperatorGate g(3, limits().joint);
  g.onOperator(op(1, msg::OPERATOR_ENABLE));
  EXPECT_EQ(g.onSupervisorState(supervisor(msg::MODE_RUNNING)), O::kRepeat);
  EXPECT_TRUE(g.enabled());
  EXPECT_EQ(g.onSupervisorState(supervisor(msg::MODE_ESTOP)), O::kApplied);
  EXPECT_TRUE(g.estop());
  EXPECT_EQ(g.onOperator(op(2, msg::OPERATOR_RESET)), O::kReset);
  // The supervisor's ESTOP heartbeat, still on the wire after the reset: no new latch.
  EXPECT_EQ(g.onSupervisorState(supervisor(msg::MODE_ESTOP)), O::kRepeat);
  EXPECT_FALSE(g.estop());
  EXPECT_EQ(g.onSupervisorState(supervisor(msg::MODE_READY)), O::kRepeat);
  EXPECT_EQ(g.onSupervisorState(supervisor(msg::MODE_FAULT)), O::kApplied);
  EXPECT_TRUE(g.estop());
  EXPECT_EQ(g.onSupervisorState(supervisor(static_cast<msg::Mode>(99))), O::kRejected);
}

TEST(OperatorGate, ALostSupervisorLatchesOnceButANeverSeenOneDoesNot) {
  OperatorGate g(3, limits().joint);
  EXPECT_FALSE(g.onSupervisorAlive(false)) << "not there yet: start-up, not a loss";
  EXPECT_FALSE(g.estop());
  EXPECT_FALSE(g.onSupervisorAlive(true));
  EXPECT_TRUE(g.onSupervisorAlive(false));
  EXPECT_TRUE(g.estop());
  EXPECT_NE(std::string(g.reason()).find("supervisor lost"), std::string::npos);
  EXPECT_FALSE(g.onSupervisorAlive(false)) << "latched once";
}

}  // namespace
