// Whole-stack benchmarks, measured side by side in one run (figures for the README/notes;
// not a pass/fail test):
//  1. raw Fast DDS ping-pong between two processes (best effort, keep-last 1): the round
//     trip of a JointState answered by a DriveCommand, on the same profiles as the stack, half
//     of it just before 2 and half just after it (the reference of 2's p50);
//  2. the stack's loop latency in real-time mode at 1 kHz (or --period): joint_state k published ->
//     drive_command k received at the gateway (the gateway's own histogram), late cycles;
//  3. lock-step throughput of the whole stack in simulated cycles per second;
// and, before and after 2, how late each CPU of this machine wakes an absolute-deadline sleep
// at the period (the floor of the late-cycle rate: a gateway that wakes 500 us late leaves the
// loop 500 us). Each runs twice: with normal scheduling, and with the services at SCHED_FIFO as
// deployed (`--rt-priority`: the loop's three at N, the supervisor at N-10, and placed the
// estimator at N-2; the ping-pong and the sleepers then run at N). Options:
// bench_stack --help (generated from Options::declare below).

#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_commander.hpp"
#include "pkm/cmdline/cmdline.hpp"
#include "pkm/dds/security.hpp"
#include "pkm/process/cpus.hpp"
#include "pkm/process/process.hpp"
#include "stack_harness.hpp"
#include "stack_priorities.hpp"

namespace {

using namespace pkm;
using namespace std::chrono_literals;

long long nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

dds::ParticipantOptions opts(int domain, const char* name) {
  dds::ParticipantOptions o;
  o.profiles_file = PKM_PROFILES;
  o.domain = domain;
  o.name = name;
  return o;
}

// The pong side: answers every JointState with a DriveCommand of the same cycle; on `cpus`
// if given (a CPU list: every thread of it, the participant's too).
int pong(int domain, int count, const char* cpus) {
  if (cpus != nullptr) process::pinTo(process::parseCpuList(cpus));
  dds::Participant p(opts(domain, "bench-pong"));
  dds::Reader<msg::JointState> in(p, dds::kJointStateTopic, "joint_state_reader");
  dds::Writer<msg::DriveCommand> out(p, dds::kDriveCommandTopic, "drive_command_writer");
  msg::JointState js;
  msg::DriveCommand cmd;
  cmd.joint({0, 1, 2});
  cmd.torque({0.0, 0.0, 0.0});
  int answered = 0;
  const long long until = nowNs() + 120'000'000'000LL;
  while (answered < count && nowNs() < until) {
    if (!in.wait(100ms)) continue;
    while (in.take(js)) {
      cmd.stamp(js.stamp());
      out.write(cmd);
      ++answered;
    }
  }
  return 0;
}

// SCHED_FIFO at prio (0: back to normal) for this thread and the threads and children it
// creates afterwards; false if refused.
bool setScheduling(int prio) {
  sched_param sp{};
  sp.sched_priority = prio;
  return sched_setscheduler(0, prio > 0 ? SCHED_FIFO : SCHED_OTHER, &sp) == 0;
}

struct Percentiles {
  double p50, p99, p999, max;
};
Percentiles percentiles(std::vector<double> v) {  // all 0 for none
  if (v.empty()) return {0, 0, 0, 0};
  std::sort(v.begin(), v.end());
  auto at = [&](double p) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()))];
  };
  return {at(0.5), at(0.99), at(0.999), v.back()};
}

// The round trips (us), ping here and pong in a child. `place`: {} for the kernel's choice, or
// {pong's CPUs, ping's CPUs}, as the loop is placed (the estimator's CPU, the gateway's).
std::vector<double> pingPong(int domain, int count, const std::vector<std::vector<int>>& place) {
  process::Options po;  // this executable as the pong side (output: the bench's own)
  po.argv = {"/proc/self/exe", "--pong", std::to_string(domain), std::to_string(count + 200)};
  if (!place.empty()) po.argv.push_back(process::formatCpuList(place[0]));
  po.output = process::Options::Output::kInherit;
  process::Process pong_process(std::move(po));
  std::vector<double> rtt;
  const std::vector<int> allowed = process::allowedCpus();
  if (!place.empty()) process::pinTo(place[1]);  // this thread, and the participant's below
  {
    dds::Participant p(opts(domain, "bench-ping"));
    dds::Writer<msg::JointState> out(p, dds::kJointStateTopic, "joint_state_writer");
    dds::Reader<msg::DriveCommand> in(p, dds::kDriveCommandTopic, "drive_command_reader");
    out.waitForReaders(1, 10s);
    msg::JointState js;
    js.joint({0, 1, 2});
    js.position({0.1, 0.2, 0.3});
    js.velocity({0, 0, 0});
    js.torque({0, 0, 0});
    msg::DriveCommand cmd;
    for (int i = 0; i < count + 200; ++i) {  // the first 200 warm up discovery and caches
      js.stamp().cycle(static_cast<std::uint64_t>(i));
      const long long t0 = nowNs();
      out.write(js);
      bool got = false;
      while (!got && nowNs() - t0 < 100'000'000LL) {
        in.wait(10ms);
        while (in.take(cmd)) got = got || cmd.stamp().cycle() == static_cast<std::uint64_t>(i);
      }
      if (got && i >= 200) rtt.push_back(static_cast<double>(nowNs() - t0) / 1e3);
      std::this_thread::sleep_for(1ms);  // pace like the 1 kHz loop
    }
  }
  if (!place.empty()) process::pinTo(allowed);
  if (!pong_process.wait(150s)) pong_process.kill9();  // it gives up by itself after 120 s
  return rtt;
}

// The raw reference of one loop run, measured as the floor is: half of its round trips before
// the loop and half after it, pooled. All before the loop (5000 round trips), its three hops
// moved between 134 and 169 us from run to run, more than the loop's own p50 did.
struct RawReference {
  // Round trips (us) of each half, [0] before the loop and [1] after it.
  std::array<std::vector<double>, 2> kernel, placed;
};

// One half (0: before the loop, 1: after it): the kernel's placement, and placed as the loop
// when `place` is given. Domains: first + 0..3, one per part.
void measureRawHalf(RawReference& r, int half, int first_domain, int count,
                    const std::vector<std::vector<int>>& place) {
  const auto h = static_cast<std::size_t>(half);
  r.kernel[h] = pingPong(first_domain + half, count, {});
  if (!place.empty()) r.placed[h] = pingPong(first_domain + 2 + half, count, place);
}

// Prints both halves pooled, with each half's p50; returns the pooled p50.
double printRoundTrips(const char* what, const std::array<std::vector<double>, 2>& halves) {
  std::vector<double> all = halves[0];
  all.insert(all.end(), halves[1].begin(), halves[1].end());
  const Percentiles p = percentiles(std::move(all));
  std::printf(
      "round trip us, %s: p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f (p50 before the loop %.1f, "
      "after it %.1f)\n",
      what, p.p50, p.p99, p.p999, p.max, percentiles(halves[0]).p50, percentiles(halves[1]).p50);
  return p.p50;
}

}  // namespace

namespace pkm::test {
double runCircle(Stack&, std::uint32_t, double, double) {
  return 0.0;
}
}  // namespace pkm::test

namespace {

using namespace pkm;
using namespace std::chrono_literals;

// The rig configuration with the control period of the gateway (a `gateway:` section of its
// own, which the rig file does not have) and of the controller set to `period`, in a file of
// this run; "" (and a message) if the rig file is not the shape this expects.
std::string configWithPeriod(double period) {
  std::ifstream in(PKM_RIG_CONFIG);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::regex gateway_section("^gateway:", std::regex::multiline);
  const std::regex controller_period("^(controller:\\n  period:) *[0-9.eE+-]+",
                                     std::regex::multiline);
  if (std::regex_search(yaml, gateway_section) || !std::regex_search(yaml, controller_period)) {
    std::fprintf(stderr, "bench_stack: %s: no 'controller:' period or a 'gateway:' section\n",
                 PKM_RIG_CONFIG);
    return "";
  }
  char value[32];
  std::snprintf(value, sizeof value, "%.9g", period);
  yaml = std::regex_replace(yaml, controller_period, std::string("$1 ") + value);
  yaml += std::string("\ngateway:\n  period: ") + value + "\n";
  const std::string path = "/tmp/bench_stack_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << yaml;
  return path;
}

// The platform's own floor for late cycles: how late an absolute-deadline sleep at the stack's
// period wakes up (at the scheduling in force), the same clock_nanosleep the gateway's
// real-time loop uses; over half a period late counts (500 us at 1 kHz). One sleeper pinned to
// each CPU, all at once and at the same deadlines, as cyclictest -S does: the stalls of this
// machine are per CPU (a 20 s probe here: CPU 0 stalled 1.6-2.6 ms about every 1.04 s, CPU 1
// less often; with no event in the guest's trace over them, and worse with the CPUs kept
// busy, so they are the host's), and one unpinned sleeper measured whichever CPU it happened
// to sit on (floors from 0.058 to 0.210 % against the same loop).
struct Window {
  std::vector<int> cpus;
  std::vector<std::vector<double>> late_us;  // [CPU][period]: how late each sleeper woke
};

std::vector<double> sleepOn(int cpu, double seconds, long long period_ns, const timespec& start) {
  process::pinTo({cpu});  // this sleeper's thread only
  timespec t = start;
  std::vector<double> late;
  const int n = static_cast<int>(seconds * 1e9 / static_cast<double>(period_ns));
  late.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    t.tv_nsec += period_ns;
    if (t.tv_nsec >= 1'000'000'000) {
      t.tv_nsec -= 1'000'000'000;
      ++t.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    late.push_back(
        static_cast<double>((now.tv_sec - t.tv_sec) * 1'000'000'000LL + (now.tv_nsec - t.tv_nsec)) /
        1e3);
  }
  return late;
}

// One sleeper per CPU this process may run on, for `seconds` (threads made here inherit the
// caller's scheduling).
Window wakeUpLateness(double seconds, long long period_ns) {
  Window w;
  w.cpus = process::allowedCpus();
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  start.tv_sec += 1;  // every sleeper started before the first deadline
  w.late_us.resize(w.cpus.size());
  std::vector<std::thread> sleepers;
  for (std::size_t k = 0; k < w.cpus.size(); ++k) {
    sleepers.emplace_back([&, k] { w.late_us[k] = sleepOn(w.cpus[k], seconds, period_ns, start); });
  }
  for (std::thread& s : sleepers) s.join();
  return w;
}

double percentOver(const std::vector<double>& v, double limit) {
  const auto n = std::count_if(v.begin(), v.end(), [&](double x) { return x > limit; });
  return 100.0 * static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(1, v.size()));
}

struct Floor {
  double any_cpu_pct = 0;    // periods in which some CPU woke late: the floor of the loop
  double worst_cpu_pct = 0;  // the worst single CPU's late wake-ups
};

// Prints each CPU's wake-up lateness over the windows (measured before and after the loop, so
// that the floor spans the loop's time: the stall rate drifts over minutes), and the latest of
// the CPUs at each period. The loop's floor is that "any CPU" rate: the loop needs every CPU it
// runs on in each cycle (placed, the gateway on one and the estimator and controller on the
// other; left to the kernel, on both), so a stall on either makes its cycle late.
Floor reportFloor(const std::vector<Window>& windows, long long period_ns) {
  const double half_us = static_cast<double>(period_ns) / 2e3;
  Floor f;
  const std::vector<int>& cpus = windows.front().cpus;
  std::vector<double> any;
  for (std::size_t k = 0; k < cpus.size(); ++k) {
    std::vector<double> all;
    std::string each;
    for (const Window& w : windows) {
      all.insert(all.end(), w.late_us[k].begin(), w.late_us[k].end());
      char part[32];
      std::snprintf(part, sizeof part, "%s%.3f", each.empty() ? "" : ", ",
                    percentOver(w.late_us[k], half_us));
      each += part;
    }
    const Percentiles p = percentiles(all);
    const double pct = percentOver(all, half_us);
    std::printf(
        "cpu %d wake-up lateness us: p50 %.0f  p99 %.0f  p99.9 %.0f  max %.0f; > %.0f us: "
        "%.3f %% (before, after: %s)\n",
        cpus[k], p.p50, p.p99, p.p999, p.max, half_us, pct, each.c_str());
    f.worst_cpu_pct = std::max(f.worst_cpu_pct, pct);
  }
  for (const Window& w : windows) {
    for (std::size_t i = 0; i < w.late_us.front().size(); ++i) {
      double latest = 0;
      for (const std::vector<double>& cpu : w.late_us) latest = std::max(latest, cpu[i]);
      any.push_back(latest);
    }
  }
  const Percentiles p = percentiles(any);
  f.any_cpu_pct = percentOver(any, half_us);
  std::printf(
      "any CPU (the latest at each period) us: p50 %.0f  p99 %.0f  p99.9 %.0f  max %.0f; "
      "> %.0f us: %.3f %%\n",
      p.p50, p.p99, p.p999, p.max, half_us, f.any_cpu_pct);
  std::printf(
      "floor (periods in which some CPU woke late): %.3f %%; the worst CPU's alone: %.3f %%\n",
      f.any_cpu_pct, f.worst_cpu_pct);
  return f;
}

struct LoopFigures {
  double p50 = 0, p99 = 0, p999 = 0, max = 0, late_pct = 0, rms = 0;
  unsigned long long cycles = 0, late = 0, trips = 0;
  std::string placement;  // the services' CPUs ("" : the kernel's choice)
  bool ok = false;
};

// Enable (once the supervisor and the gateway confirm it) and the demo circle for `duration`
// (once the supervisor accepts it), through the operator / trajectory client of `pkm enable` and
// `pkm circle` (pkm::stack_client); false, with the reason on stdout, otherwise.
bool enableAndCircle(test::Stack& stack, double duration) {
  try {
    stack_client::Commander commander(stack.participant(), 10s);
    commander.operate(msg::OPERATOR_ENABLE);
    // id 0: a fresh one; 2 readers: the supervisor and the controller.
    const stack_client::Verdict v =
        commander.submit(test::circle(0, 0.30, 0.0, 0.08, 1.0, duration), 2);
    if (!v.accepted) std::printf("the demo circle was rejected: %s\n", v.reason.c_str());
    return v.accepted;
  } catch (const std::exception& e) {
    std::printf("%s\n%s\n", e.what(), stack.logs().c_str());
    return false;
  }
}

// The stack's four services as `pkm launch` deploys them: at the priorities of
// stack_client::servicePriority (the loop's three at rt_priority, the supervisor 10 below; 0:
// normal scheduling for all); placed with `last`, as `pkm launch --cpus auto`: the
// gateway on the last CPU, the others together on the one before it, and then the estimator 2
// below the controller. `last`: {} (not placed) or process::lastCpus(2), {the others' CPU, the
// gateway's}. Returns the placement, for the report ("" if none).
std::string startAt(test::Stack& stack, int rt_priority,
                    const std::vector<std::vector<int>>& last) {
  for (const char* name : {"supervisor", "estimator", "controller", "gateway"}) {
    const int prio = stack_client::servicePriority(name, rt_priority, !last.empty());
    std::vector<std::string> extra;
    if (prio > 0) extra = {"--rt-priority", std::to_string(prio)};
    if (!last.empty()) {
      const bool gateway = std::strcmp(name, "gateway") == 0;
      extra.insert(extra.end(), {"--cpus", process::formatCpuList(last[gateway ? 1 : 0])});
    }
    stack.start(name, extra);
  }
  if (last.empty()) return "";
  return "gateway on CPU " + process::formatCpuList(last[1]) +
         ", estimator, controller and supervisor on CPU " + process::formatCpuList(last[0]);
}

// The stack in real-time mode for `seconds` of the demo circle. The latency percentiles are the
// gateway's histogram since it started (a second or so of start-up included); late cycles are
// counted over the measured window only. observe: the harness subscribes to joint_state,
// ee_state and drive_command too, as a recorder would; otherwise the loop's topics have only the
// stack's own readers, as pkm launch runs it (each extra best-effort reader is one more datagram
// its writer sends, in match order, perhaps before the loop's next service's).
LoopFigures runLoop(const std::string& config, double seconds, int rt_priority,
                    const std::vector<std::vector<int>>& place, bool observe) {
  LoopFigures f;
  test::Stack stack(config, /*lockstep=*/false, /*ros2_names=*/false, /*security_dir=*/"",
                    /*cyclic_readers=*/observe);
  f.placement = startAt(stack, rt_priority, place);
  if (!stack.waitMode(msg::MODE_READY, 60s)) {
    std::printf("stack did not come up\n%s\n", stack.logs().c_str());
    return f;
  }
  if (!enableAndCircle(stack, seconds + 5)) return f;
  msg::DriveStatus first, last;
  stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto&) { return true; }, 10s, &first);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    stack.waitFor<msg::DriveStatus>(
        *stack.drive_status, [](const auto&) { return true; }, 1s, &last);
  }
  msg::ControllerStatus c;
  stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [](const auto&) { return true; }, 2s, &c);
  f.p50 = last.latency_p50_us();
  f.p99 = last.latency_p99_us();
  f.p999 = last.latency_p999_us();
  f.max = last.latency_max_us();
  f.cycles = last.cycles() - first.cycles();
  f.late = last.late_cycles() - first.late_cycles();
  f.trips = last.watchdog_trips() - first.watchdog_trips();
  f.late_pct = 100.0 * static_cast<double>(f.late) /
               static_cast<double>(std::max<unsigned long long>(1, f.cycles));
  f.rms = c.rms_error();
  f.ok = true;
  return f;
}

double runLockstep(const std::string& config, double seconds, int rt_priority) {
  test::Stack stack(config, /*lockstep=*/true);
  startAt(stack, rt_priority, {});
  if (!stack.waitMode(msg::MODE_READY, 60s) || !enableAndCircle(stack, 1e6)) return 0.0;
  msg::DriveStatus a, b;
  stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto&) { return true; }, 10s, &a);
  const long long t0 = nowNs();
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    stack.waitFor<msg::DriveStatus>(
        *stack.drive_status, [](const auto&) { return true; }, 1s, &b);
  }
  const double dt = static_cast<double>(nowNs() - t0) / 1e9;
  return static_cast<double>(b.cycles() - a.cycles()) / dt;
}

// bench_stack's options and their generated help (pkm::cmdline, as pkm and the services).
struct Options {
  double seconds = 60.0;
  double period = 0.0;  // 0: the rig configuration's
  int pings = 5000;
  int rt = 80;
  std::string only;  // "loop" or "lockstep": one part only
  std::string cpus = "auto";
  bool observers = false;
  std::string profile;
  std::string servers;
  std::string security;
  bool statistics = false;
  bool ros2_names = false;

  void declare(CLI::App& app) {
    namespace cmdline = pkm::cmdline;
    cmdline::setUp(
        app, "bench_stack", "",
        "Whole-stack benchmarks (starts the real service processes; about ten minutes with the\n"
        "defaults): raw Fast DDS ping-pong, the stack's loop latency at its period (1 kHz unless\n"
        "--period) in real-time mode, each CPU's wake-up lateness at that period before and\n"
        "after it (the floor of the late cycles: periods in which some CPU woke late), each\n"
        "with normal scheduling and with SCHED_FIFO; then lock-step throughput.\n");
    cmdline::value(app, "seconds", seconds, "S", "of the demo circle per loop-latency run")
        ->default_str("60")
        ->check(cmdline::numberIn(1e-9, 1e9, "a positive number"));
    cmdline::value(app, "pings", pings, "N",
                   "raw ping-pong round trips per placement and scheduling, half before the "
                   "loop run and half after it")
        ->default_str("5000")
        ->check(cmdline::integerIn(2, 100000000, "an integer 2..100000000"));
    cmdline::value(app, "rt-priority", rt, "P",
                   "SCHED_FIFO priority of the second runs, 1..99 (the supervisor's N-10, and "
                   "placed the estimator's N-2, as deployed)")
        ->default_str("80")
        ->check(cmdline::integerIn(1, 99, "an integer 1..99"));
    cmdline::value(app, "only", only, "loop|lockstep", "one part only")
        ->check(cmdline::oneOf({"loop", "lockstep"}, "loop or lockstep"));
    cmdline::value(app, "cpus", cpus, "auto|none",
                   "the services' CPUs in the SCHED_FIFO loop run: as pkm launch --cpus auto "
                   "(the gateway on the last CPU, the others on the one before it), or none "
                   "(the kernel's choice, as with normal scheduling)")
        ->default_str("auto")
        ->check(cmdline::oneOf({"auto", "none"}, "auto or none"));
    cmdline::value(app, "period", period, "S",
                   "the stack's control period in s, gateway and controller (0.0005: 2 kHz)")
        ->default_str("the rig configuration's, 0.001: 1 kHz")
        ->check(cmdline::numberIn(1e-4, 0.1, "a period 0.0001..0.1 s"));
    cmdline::value(app, "dds-participant", profile, "PROFILE", "participant profile for every part")
        ->envname("PKM_DDS_PARTICIPANT");
    cmdline::value(app, "discovery-server", servers, "IP:PORT[;IP:PORT]",
                   "every part discovers through that running Fast DDS Discovery Server")
        ->envname("PKM_DISCOVERY_SERVER");
    cmdline::value(app, "security", security, "DIR",
                   "DDS Security (deploy/security/make-pki.sh) for the stack parts: the services "
                   "with their own identities, the harness as operator. The raw ping-pong is "
                   "skipped: no identity may both read joint_state and write drive_command")
        ->envname("PKM_SECURITY");
    cmdline::flag(app, "dds-statistics", statistics,
                  "Fast DDS statistics writers in every participant (also $PKM_DDS_STATISTICS=1)");
    cmdline::flag(app, "observers", observers,
                  "the harness subscribes to joint_state, ee_state and drive_command in the loop "
                  "runs, as a recorder would (default: only the stack's own readers, as pkm "
                  "launch runs it)");
    cmdline::flag(app, "ros2-names", ros2_names,
                  "ROS 2 topic and type names, rt/pkm/... (also $PKM_ROS2_NAMES=1)");
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "--pong") == 0)
    return pong(std::atoi(argv[2]), std::atoi(argv[3]), argc >= 5 ? argv[4] : nullptr);
  Options o;
  CLI::App app;
  o.declare(app);
  if (pkm::cmdline::helpWanted(std::vector<std::string>(argv + 1, argv + argc))) {
    std::fputs(pkm::cmdline::help(app).c_str(), stdout);
    return 0;
  }
  try {
    pkm::cmdline::parse(app, argc, argv);
  } catch (const pkm::cmdline::UsageError& e) {
    std::fprintf(stderr, "bench_stack: %s (see bench_stack --help)\n", e.what());
    return 2;
  }
  // Switches: the harness and every service it starts read them from the environment.
  if (o.statistics) setenv("PKM_DDS_STATISTICS", "1", 1);
  if (o.ros2_names) setenv("PKM_ROS2_NAMES", "1", 1);
  const double seconds = o.seconds;
  const double period = o.period;
  const int pings = o.pings;
  const int rt = o.rt;
  const std::string& only = o.only;
  const std::string& profile = o.profile;
  const std::string& servers = o.servers;
  const std::string& security = o.security;
  const int base = 150 + static_cast<int>(getpid() % 40);
  bool all_met = true;
  const std::string config = period > 0.0 ? configWithPeriod(period) : PKM_RIG_CONFIG;
  if (config.empty()) return 1;
  const double period_s = period > 0.0 ? period : 1e-3;
  const long long period_ns = std::llround(period_s * 1e9);
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g kHz", 1e-3 / period_s);
  std::printf("period: %g s (%s)%s\n", period_s, rate,
              period > 0.0 ? (", configuration " + config).c_str() : "");
  // The harness and every service it starts take the participant profile from the environment.
  if (!profile.empty()) setenv("PKM_DDS_PARTICIPANT", profile.c_str(), 1);
  // The harness and the services take DDS Security from the environment too (the services
  // with their own identities; PKM_IDENTITY would override that, so it goes).
  if (!security.empty()) setenv("PKM_SECURITY", security.c_str(), 1);
  unsetenv("PKM_IDENTITY");
  // The profile in force: with security on and none named, the secured (unicast) one.
  const std::string profile_in_force = dds::participantProfile(dds::ParticipantOptions{});
  std::printf("participant profile: %s\n", profile_in_force.c_str());
  if (!servers.empty()) {
    dds::parseDiscoveryServers(servers, "--discovery-server");  // throws: one line, exit 1
    setenv("PKM_DISCOVERY_SERVER", servers.c_str(), 1);
  }
  std::string source;
  const std::string in_force = dds::defaultDiscoveryServers(&source);
  std::printf("discovery: %s\n", !in_force.empty() ? (source + "=" + in_force).c_str()
                                 : profile_in_force == "pkm_participant_secured"
                                     ? "unicast initial peers (the profile's)"
                                     : "multicast (the profile's)");
  const bool secured = !dds::defaultSecurityDir().empty();
  std::printf("%s\n", dds::securityNotice(dds::ParticipantOptions{}).c_str());
  for (const char* v : {"PKM_DDS_STATISTICS", "PKM_ROS2_NAMES"}) {
    const char* e = std::getenv(v);
    std::printf("%s: %s\n", v, e != nullptr && std::strcmp(e, "1") == 0 ? "on" : "off");
  }

  for (const int prio : {0, rt}) {
    if (only == "lockstep") break;
    const char* sched = prio > 0 ? "SCHED_FIFO" : "normal scheduling";
    if (prio > 0 && !setScheduling(prio)) {
      std::printf("== SCHED_FIFO %d refused here: real-time figures skipped\n", prio);
      all_met = false;
      break;
    }
    // Half before the loop and half after it, together as long as the loop: the platform's
    // stalls are rare (about one a second here), and 10 s of them gave floors from 0.000 to
    // 0.190 % against the same loop.
    std::vector<Window> windows{wakeUpLateness(seconds / 2, period_ns)};
    // Placed as pkm launch --cpus auto ({the others' CPU, the gateway's}; {} on one CPU), in the
    // SCHED_FIFO run only (secured too: each secured service then runs every thread at one
    // priority, svc::applyRealtime).
    const std::vector<std::vector<int>> place =
        prio > 0 && o.cpus == "auto" ? process::lastCpus(2) : std::vector<std::vector<int>>{};
    // The raw reference, half before the loop and half after it (as the floor's windows).
    // Placed as the loop will be, it is the loop's own hops: two between the gateway's CPU and
    // the other, one within it (left to the kernel, two processes share a CPU or not from run
    // to run: 148-234 us round trips against the same build).
    RawReference raw;
    const int raw_domain = base + (prio > 0 ? 4 : 0);
    const int half_pings = pings / 2;
    if (secured) {
      std::printf(
          "== raw Fast DDS ping-pong skipped: DDS Security on, and no identity may both "
          "read joint_state and write drive_command\n");
    } else {
      std::printf(
          "== raw Fast DDS ping-pong, two processes, best effort, %s (%d round trips before the "
          "loop, %d after it)\n",
          sched, half_pings, half_pings);
      measureRawHalf(raw, 0, raw_domain, half_pings, place);
    }
    setScheduling(0);

    std::printf("== stack loop latency, real-time mode, %s, %.0f s of the demo circle, %s\n", rate,
                seconds, sched);
    const LoopFigures f = runLoop(config, seconds, prio, place, o.observers);
    if (!f.ok) return 1;
    if (prio > 0 && !setScheduling(prio)) return 1;  // granted a minute ago
    double three_hops = 0.0;
    if (!secured) {
      measureRawHalf(raw, 1, raw_domain, half_pings, place);
      std::printf("== raw Fast DDS ping-pong, %s, pooled\n", sched);
      three_hops = 3.0 * printRoundTrips("the kernel's placement", raw.kernel) / 2.0;
      if (!place.empty()) {
        const std::string where = "placed as the loop (ping on CPU " +
                                  process::formatCpuList(place[1]) + ", pong on CPU " +
                                  process::formatCpuList(place[0]) + ")";
        three_hops = 3.0 * printRoundTrips(where.c_str(), raw.placed) / 2.0;
      }
      std::printf("three raw one-way hops (p50%s): %.1f us\n", place.empty() ? "" : ", placed",
                  three_hops);
    }
    windows.push_back(wakeUpLateness(seconds / 2, period_ns));
    setScheduling(0);
    std::printf(
        "== platform: %s absolute-deadline sleep, one per CPU, %.0f s before and %.0f s after "
        "the loop, %s\n",
        rate, seconds / 2, seconds / 2, sched);
    const Floor floor = reportFloor(windows, period_ns);
    std::printf("placement: %s\n", f.placement.empty() ? "the kernel's" : f.placement.c_str());
    std::printf("readers of the loop's topics: %s\n",
                o.observers ? "the stack's and the harness's (--observers)" : "the stack's only");
    std::printf("loop latency us: p50 %.0f  p99 %.0f  p99.9 %.0f  max %.0f\n", f.p50, f.p99, f.p999,
                f.max);
    std::printf(
        "late cycles: %llu of %llu (%.3f %%)   watchdog trips: %llu   tracking RMS %.3g m\n",
        f.late, f.cycles, f.late_pct, f.trips, f.rms);
    // Secured there is no raw reference (no identity may play both ends): said, not judged.
    const auto p50Met = [&](double factor) { return secured || f.p50 <= factor * three_hops; };
    const auto p50Verdict = [&](double factor) {
      if (secured) return std::string("p50: no raw reference with DDS Security");
      char out[96];
      std::snprintf(out, sizeof out, "p50 <= %g x three hops (%.0f us): %s", factor,
                    factor * three_hops, p50Met(factor) ? "met" : "NOT met");
      return std::string(out);
    };
    const bool p50_ok = p50Met(2.0);
    const bool p99_ok = f.p99 <= 1000.0;
    const bool late_ok = f.late_pct < 0.1;
    std::printf("targets: %s; p99 <= 1000 us: %s; late < 0.1 %%: %s\n", p50Verdict(2.0).c_str(),
                p99_ok ? "met" : "NOT met", late_ok ? "met" : "NOT met");
    all_met = all_met && (prio == 0 || (p50_ok && p99_ok && late_ok));
    // Issue 14's targets: at 1 kHz p50 within 1.3x three raw hops, p99.9 below 1 ms, late
    // cycles at most 1.5x the floor above; at 2 kHz p99 below 400 us, late at most 2x it. The
    // floor is the "any CPU" one (reportFloor); the verdict against the worst CPU's alone, the
    // floor of a loop that ran on one CPU, is printed beside it.
    const auto against = [&](double factor) {
      char out[160];
      std::snprintf(out, sizeof out,
                    "late <= %.1f x floor (%.3f %%): %s; against the worst CPU's (%.3f %%): %s",
                    factor, factor * floor.any_cpu_pct,
                    f.late_pct <= factor * floor.any_cpu_pct ? "met" : "NOT met",
                    factor * floor.worst_cpu_pct,
                    f.late_pct <= factor * floor.worst_cpu_pct ? "met" : "NOT met");
      return std::string(out);
    };
    if (period_ns == 1'000'000) {
      std::printf("issue 14 targets: %s; p99.9 < 1000 us: %s; %s\n", p50Verdict(1.3).c_str(),
                  f.p999 < 1000.0 ? "met" : "NOT met", against(1.5).c_str());
    } else if (period_ns == 500'000) {
      std::printf("issue 14 targets: p99 < 400 us: %s; %s\n", f.p99 < 400.0 ? "met" : "NOT met",
                  against(2.0).c_str());
    }
  }

  if (only == "loop") return 0;
  std::printf("== lock-step throughput, normal scheduling (the launcher's lock-step default)\n");
  const double ls = runLockstep(config, 10.0, 0);
  std::printf("lock-step: %.0f simulated cycles per second (target >= 3000): %s\n", ls,
              ls >= 3000 ? "met" : "NOT met");
  if (only.empty()) {
    std::printf("summary: real-time targets with SCHED_FIFO %s; lock-step %s\n",
                all_met ? "met" : "NOT met", ls >= 3000 ? "met" : "NOT met");
  }
  return 0;
}
