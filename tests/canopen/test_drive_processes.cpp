// pkm-drive-gateway and pkm-drive-emulator as processes over the unix stand-in and real DDS in
// lock-step, the test playing the controller: enable, every injected fault reported on
// joint_state / drive_status and ending in a safe state, the watchdog's quick stop, a gateway
// restart, and the full stack tracking the demo circle through gateway + emulator.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "drive_processes.hpp"
#include "run_command.hpp"

namespace pkm::test {
namespace {

using namespace std::chrono_literals;

struct DriveProcesses : ::testing::Test {
  DriveProcesses() : emulator(dir()), stack(PKM_RIG_CAN_CONFIG), loop(stack) {}
  static std::string dir() {
    const std::string d = "/tmp/pkm-stack-" + std::to_string(getpid());
    std::system(("mkdir -p " + d).c_str());
    return d;
  }
  void startGateway() { stack.start("gateway", {"--transport", emulator.bus()}); }
  /// The gateway up with its drives found disabled, then enabled by the operator.
  bool startEnabled() {
    startGateway();
    if (!loop.until([](const auto& js) { return allStates(js, msg::DRIVE_DISABLED); }, 20s))
      return false;
    stack.operatorCommand(msg::OPERATOR_ENABLE);
    return loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s);
  }

  std::string logs() { return stack.logs() + "----- emulator -----\n" + emulator.log(); }
  bool statusWhere(const std::function<bool(const msg::DriveStatus&)>& pred,
                   msg::DriveStatus* out = nullptr) {
    msg::DriveStatus s;
    // drive_status is published on change and at 10 Hz of gateway time: keep the cycles going.
    const auto end = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < end) {
      loop.until([](const msg::JointState&) { return true; }, 100ms);
      while (stack.drive_status->take(s)) {
        if (pred(s)) {
          if (out != nullptr) *out = s;
          return true;
        }
      }
    }
    return false;
  }
  Emulator emulator;  // first up, last down: the bus outlives the gateway
  Stack stack;
  CommandLoop loop;
};

TEST_F(DriveProcesses, EnableRunAndEveryFaultEndsSafely) {
  startGateway();
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_DISABLED); }, 20s))
      << logs();
  EXPECT_EQ(loop.last.joint(), (std::vector<int>{0, 1, 2}));
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();
  // A torque command reaches the drives and comes back as 6077h (2.5 mN m resolution).
  ASSERT_TRUE(loop.until([](const auto& js) { return std::fabs(js.torque()[0] - 0.2) < 1.3e-3; },
                         5s, true, {0.2, 0.0, 0.0}))
      << logs();

  // EMCY / drive fault on node 2.
  EXPECT_EQ(emulator.command("fault 2 0x2310").rfind("ok", 0), 0U);
  ASSERT_TRUE(
      loop.until([](const auto& js) { return js.drive_state()[1] == msg::DRIVE_FAULT; }, 5s))
      << logs();
  EXPECT_EQ(loop.last.drive_state()[0], msg::DRIVE_ENABLED);  // the others go on
  msg::DriveStatus st;
  ASSERT_TRUE(statusWhere(
      [](const auto& s) { return s.fault_code().size() == 3 && s.fault_code()[1] == 0x00012310U; },
      &st))
      << logs();
  EXPECT_NE(std::string(st.message()).find("continuous over-current"), std::string::npos)
      << st.message();
  EXPECT_NE(emulator.command("status").find("node 2: operational, fault"), std::string::npos);
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();

  // A drive whose heartbeat stops.
  emulator.command("heartbeat 3 off");
  ASSERT_TRUE(
      loop.until([](const auto& js) { return js.drive_state()[2] == msg::DRIVE_FAULT; }, 10s))
      << logs();
  ASSERT_TRUE(statusWhere([](const auto& s) {
    return s.fault_code().size() == 3 && s.fault_code()[2] == 0x00028130U;
  })) << logs();
  EXPECT_NE(emulator.command("status").find("node 3: operational, switch on disabled"),
            std::string::npos);
  emulator.command("heartbeat 3 on");
  loop.until([](const auto&) { return false; }, 300ms);
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();

  // A drive that refuses to enable (after a disable).
  emulator.command("refuse-enable 1 on");
  stack.operatorCommand(msg::OPERATOR_DISABLE);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_DISABLED); }, 10s))
      << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  ASSERT_TRUE(
      loop.until([](const auto& js) { return js.drive_state()[0] == msg::DRIVE_FAULT; }, 20s))
      << logs();
  EXPECT_EQ(loop.last.drive_state()[1], msg::DRIVE_ENABLED);
  emulator.command("refuse-enable 1 off");
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();

  // Bus-off for 600 ms: every drive faulted; the drives stop by themselves (no master heartbeat).
  emulator.command("bus-off 600");
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_FAULT); }, 10s))
      << logs();
  ASSERT_TRUE(statusWhere([](const auto& s) {
    return s.fault_code().size() == 3 && s.fault_code()[0] == 0x00058140U;
  })) << logs();
  loop.until([](const auto&) { return false; }, 1s);
  const std::string after = emulator.command("status");
  EXPECT_EQ(after.find("operation enabled"), std::string::npos) << after;
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();

  // Garbage frames and wrong lengths on the bus: the gateway lives on, faults are reported.
  emulator.command("garbage 300");
  loop.until([](const auto&) { return false; }, 1s);
  for (int attempt = 0; attempt < 5 && !allStates(loop.last, msg::DRIVE_ENABLED); ++attempt) {
    stack.operatorCommand(msg::OPERATOR_RESET);
    loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 3s);
  }
  EXPECT_TRUE(allStates(loop.last, msg::DRIVE_ENABLED)) << logs();

  // A clean stop leaves the drives disabled.
  EXPECT_EQ(stack.stop("gateway"), 0) << logs();
  const std::string end = emulator.command("status");
  EXPECT_EQ(end.find("operation enabled"), std::string::npos) << end;
  EXPECT_NE(end.find("node 1: pre-operational, switch on disabled"), std::string::npos) << end;
}

TEST_F(DriveProcesses, WatchdogQuickStopsAndCommandsResume) {
  ASSERT_TRUE(startEnabled()) << logs();
  // No commands: in lock-step the gateway advances after its timeout; after 5 cycles the
  // watchdog quick-stops the drives (605Ah = 6: they brake and stay in quick stop active).
  ASSERT_TRUE(
      loop.until([](const auto& js) { return allStates(js, msg::DRIVE_QUICK_STOP); }, 10s, false))
      << logs();
  EXPECT_NE(emulator.command("status").find("quick stop active"), std::string::npos);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();
}

// The bus goes away under a running gateway (the emulator, which is the unix stand-in's hub,
// exits): sends fail and the socket closes; every drive is reported unreachable (0x8100),
// nothing crashes, and the gateway keeps publishing.
TEST_F(DriveProcesses, ALostTransportIsReportedAndEndsInASafeState) {
  ASSERT_TRUE(startEnabled()) << logs();
  emulator.stop();
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_FAULT); }, 10s))
      << logs();
  ASSERT_TRUE(statusWhere([](const auto& s) {
    return s.fault_code().size() == 3 && s.fault_code()[0] == 0x00058100U &&
           s.fault_code()[2] == 0x00058100U;
  })) << logs();
  // The event log is written by its own thread: wait for the line while the cycles go on.
  EXPECT_TRUE(loop.until(
      [&](const auto&) {
        return stack.logs().find("CAN transport cannot send") != std::string::npos;
      },
      10s))
      << logs();
  // Still alive and cycling (lock-step: its timeout paces it), and a reset does not bring
  // back drives it cannot reach.
  stack.operatorCommand(msg::OPERATOR_RESET);
  EXPECT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_FAULT); }, 5s))
      << logs();
  EXPECT_EQ(stack.stop("gateway"), 0) << logs();
}

TEST_F(DriveProcesses, GatewayRestartFindsTheDrivesAndMakesThemSafe) {
  startGateway();
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_DISABLED); }, 20s))
      << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s,
                         true, {0.1, 0.1, 0.1}))
      << logs();
  const pid_t gateway = childRunning(PKM_SIM_GATEWAY);
  stack.kill9("gateway");
  if (gateway > 0) dds::removeDataSharingSegments({gateway});
  // The drives notice the silent master (250 ms) and stop by themselves.
  usleep(400000);  // letting the drives' heartbeat consumer time out, not synchronising
  const std::string orphaned = emulator.command("status");
  EXPECT_EQ(orphaned.find("operation enabled"), std::string::npos) << orphaned;
  startGateway();
  // Found in fault (heartbeat error 0x8130): reported, nothing enabled without the operator.
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_FAULT); }, 20s))
      << logs();
  ASSERT_TRUE(statusWhere([](const auto& s) {
    return s.fault_code().size() == 3 && s.fault_code()[0] == 0x00018130U;
  })) << logs();
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_DISABLED); }, 10s))
      << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  ASSERT_TRUE(loop.until([](const auto& js) { return allStates(js, msg::DRIVE_ENABLED); }, 10s))
      << logs();
}

// The demo circle through the full stack (supervisor, estimator, controller, lock-step); the
// RMS error the controller reports over the motion.
double runDemoCircle(Stack& stack, const std::function<std::string()>& logs) {
  EXPECT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  const std::uint32_t id = 1;
  stack.trajectory->write(circle(id, 0.30, 0.0, 0.08, 1.0, 3.0));
  EXPECT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [&](const auto& x) { return x.accepted_trajectory() == id; }, 10s))
      << logs();
  msg::ControllerStatus c;
  EXPECT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [&](const auto& x) { return x.trajectory_id() == id; }, 20s))
      << logs();
  EXPECT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [&](const auto& x) { return x.trajectory_id() == 0; }, 180s, &c))
      << logs();
  msg::SupervisorState s;
  EXPECT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor,
      [](const auto& x) { return x.mode() != msg::MODE_ESTOP && x.mode() != msg::MODE_FAULT; }, 5s,
      &s));
  return c.rms_error();
}

// The full stack with the drive gateway and the emulator in the sim gateway's place tracks the
// demo circle within twice the error of the same stack with the sim gateway.
TEST(DriveStack, TracksTheDemoCircleWithinTwiceTheSimGatewayStack) {
  double can_rms = 0.0, sim_rms = 0.0;
  const std::string dir = DriveProcesses::dir();
  {
    Emulator emulator(dir);
    Stack stack(PKM_RIG_CAN_CONFIG);
    for (const char* n : {"supervisor", "estimator", "controller"}) stack.start(n);
    stack.start("gateway", {"--transport", emulator.bus()});
    can_rms = runDemoCircle(
        stack, [&] { return stack.logs() + "----- emulator -----\n" + emulator.log(); });
  }
  {
    Stack stack(PKM_RIG_CONFIG);
    for (const char* n : {"supervisor", "estimator", "controller"}) stack.start(n);
    Child sim({PKM_REAL_SIM_GATEWAY, "--config", PKM_RIG_CONFIG, "--dds-profiles", PKM_PROFILES,
               "--domain", std::to_string(stack.domain()), "--lockstep"},
              dir + "/sim-gateway.log");
    sim_rms = runDemoCircle(stack,
                            [&] { return stack.logs() + "----- sim gateway -----\n" + sim.log(); });
  }
  const auto r = runCommand(std::string(PKM_EXE) + " track --config " + PKM_RIG_CONFIG +
                            " --controller computed-torque --trajectory circle --center 0.30,0.0"
                            " --radius 0.08 --frequency 1 --duration 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double single = nlohmann::json::parse(r.out)["rms_error"].get<double>();
  RecordProperty("can_stack_rms_error", std::to_string(can_rms));
  RecordProperty("sim_stack_rms_error", std::to_string(sim_rms));
  RecordProperty("single_process_rms_error", std::to_string(single));
  std::printf(
      "demo circle RMS error: %.3g m gateway + emulator (CAN), %.3g m sim gateway, %.3g m one "
      "process\n",
      can_rms, sim_rms, single);
  EXPECT_GT(can_rms, 0.0);
  EXPECT_GT(sim_rms, 0.0);
  EXPECT_LT(can_rms, 2.0 * sim_rms)
      << "CAN stack " << can_rms << " m vs sim gateway stack " << sim_rms << " m";
}

// A drive fault on the bus reaches the supervisor through joint_state and drive_status, and the
// drive fault table (supervisor_core.hpp) decides: over-current is degraded mode with the
// remaining two drives (the paper's redundancy), a following error stops the stack (FAULT),
// and a fault that leaves fewer than two drives is an ESTOP.
TEST(DriveStack, DriveFaultsDegradeThenStopTheStack) {
  const std::string dir = DriveProcesses::dir();
  Emulator emulator(dir);
  Stack stack(PKM_RIG_CAN_CONFIG);
  for (const char* n : {"supervisor", "estimator", "controller"}) stack.start(n);
  stack.start("gateway", {"--transport", emulator.bus()});
  auto logs = [&] { return stack.logs() + "----- emulator -----\n" + emulator.log(); };
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  EXPECT_EQ(emulator.command("fault 3 0x2310").rfind("ok", 0), 0U);
  msg::SupervisorState s;
  ASSERT_TRUE(stack.waitMode(msg::MODE_DEGRADED, 20s, &s)) << logs();
  EXPECT_EQ(s.active_joints(), (std::vector<int>{0, 1})) << "theta3 dropped";
  // The reset clears the drive's fault: every drive back.
  stack.operatorCommand(msg::OPERATOR_RESET);
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 20s, &s)) << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  // EMCY 8611h following error of node 2: FAULT, naming the joint, the code and the class.
  EXPECT_EQ(emulator.command("fault 2 0x8611").rfind("ok", 0), 0U);
  ASSERT_TRUE(stack.waitMode(msg::MODE_FAULT, 20s, &s)) << logs();
  EXPECT_NE(std::string(s.reason()).find("theta2: drive fault 8611h following error"),
            std::string::npos)
      << s.reason();
  EXPECT_EQ(emulator.command("fault 1 0x7305").rfind("ok", 0), 0U);
  ASSERT_TRUE(stack.waitMode(msg::MODE_ESTOP, 20s)) << logs();
  // The gateway quick-stops the last drive at its next cycle.
  std::string st = emulator.command("status");
  for (int i = 0; i < 100 && st.find("operation enabled") != std::string::npos; ++i) {
    stack.waitMode(msg::MODE_READY, 50ms);  // (a bounded wait on DDS data, nothing expected)
    st = emulator.command("status");
  }
  EXPECT_EQ(st.find("operation enabled"), std::string::npos) << st;
}

// The four-chain design variant (deploy/config/four-chain.yaml, d = 2) through the real
// processes: pkm launch sim in lock-step with its four actuated joints (every service reads the
// same file), the demo circle within the demo's bounds and tracked about as `pkm track` tracks
// it (computed torque: 0.134 mm there; 0.12 mm here).
TEST(FourChainStack, TheLockstepDemoRunsWithFourDrives) {
  const std::string out = DriveProcesses::dir() + "/four-chain-demo";
  const int domain = test::testDomain();
  const auto r = runCommand(std::string(PKM_EXE) + " launch sim --lockstep --demo --config " +
                            PKM_FOUR_CHAIN_CONFIG + " --out " + out + " --domain " +
                            std::to_string(domain) + " --ready-timeout 60");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("[launch] demo passed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[launch] stopped: every service exited cleanly"), std::string::npos)
      << r.out;
  std::ifstream in(out + "/report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_TRUE(report["passed"].get<bool>()) << report.dump(2);
  const double rms = report["tracking"]["rms_error_m"].get<double>();
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 0.5e-3) << report.dump(2);
}

// The four-chain variant through the CAN path (deploy/config/four-chain-can.yaml): pkm launch
// can-sim with four emulated drives at 800 Hz, the most a round rate below the 961 Hz that four
// drives allow on 1 Mbit/s. The bus budget by hand: SYNC (0 data bytes) 55 bits, RPDO (4) 95,
// TPDO (8) 135 worst case with stuff bits: 55 + 4 x (95 + 135) = 975 bits of cyclic frames, 78.0 %
// of a 1250-bit period; one heartbeat (1 byte, 65) ahead of them: done after 1040 bits. The same
// file at 1 kHz is refused at start-up with that load.
TEST(FourChainStack, LaunchCanSimRunsTheDemoWithFourEmulatedDrivesAt800Hz) {
  const std::string out = DriveProcesses::dir() + "/four-chain-can-sim-demo";
  const int domain = test::testDomain();
  const auto r = runCommand(std::string(PKM_EXE) + " launch can-sim --lockstep --demo --config " +
                            PKM_FOUR_CHAIN_CAN_CONFIG + " --out " + out + " --domain " +
                            std::to_string(domain) + " --ready-timeout 60");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("pkm-drive-emulator: 4 drives on"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("period 1.25 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("worst case 975 bits with stuff bits = 78.0% of 1000000 bit/s at 800 Hz; "
                       "last cyclic frame done after at most 1040 bits"),
            std::string::npos)
      << r.out;
  for (int node = 1; node <= 4; ++node) {
    EXPECT_NE(r.out.find("theta" + std::to_string(node) + " (node " + std::to_string(node) +
                         "): 'pkm emulated servo drive"),
              std::string::npos)
        << node << "\n"
        << r.out;
  }
  EXPECT_NE(r.out.find("[launch] demo passed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[launch] stopped: every service exited cleanly"), std::string::npos)
      << r.out;
  const std::size_t stop_at = r.out.find("[launch] demo passed");
  for (const char* spurious : {"no TPDO", "ESTOP", "heartbeat lost", "CAN transport cannot send"}) {
    EXPECT_EQ(r.out.find(spurious, stop_at), std::string::npos) << spurious << "\n" << r.out;
  }
  std::ifstream in(out + "/report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_TRUE(report["passed"].get<bool>()) << report.dump(2);
  const double rms = report["tracking"]["rms_error_m"].get<double>();
  std::printf("four drives on CAN at 800 Hz: demo RMS %.3g mm\n", rms * 1e3);
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 0.5e-3) << report.dump(2);

  // The same file at 1 kHz: refused before the bus is opened, with the load.
  const std::string yaml = DriveProcesses::dir() + "/four-chain-can-1khz.yaml";
  {
    std::ifstream src(PKM_FOUR_CHAIN_CAN_CONFIG);
    std::stringstream ss;
    ss << src.rdbuf();
    std::string text = ss.str();
    const std::string from = "gateway:\n  period: 0.00125";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(), "gateway:\n  period: 0.001");
    std::ofstream(yaml) << text;
  }
  const auto refused =
      runCommand(std::string(PKM_SIM_GATEWAY) + " --config " + yaml + " --dds-profiles " +
                 PKM_PROFILES + " --domain " + std::to_string(domain) +
                 " --transport unix:" + DriveProcesses::dir() + "/no-such-bus");
  EXPECT_EQ(refused.exit_code, 1) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("drives_can: 4 drives at 1000 Hz need up to 1040 bits per cycle"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("at most 961 Hz"), std::string::npos) << refused.err;
}

// The four-chain variant on CAN with drives lost by their own EMCY (the drive fault table:
// over-current and over-temperature are DEGRADED): theta3, then theta1 faulted in the emulator,
// the stack goes on with theta2, theta4 (exactly actuated) and tracks the demo circle (clear of
// their singular curve); a third drive faulted is an ESTOP.
TEST(FourChainStack, TwoOfFourCanDrivesFaultedDegradeOnTheRemainingPair) {
  const std::string dir = DriveProcesses::dir();
  Emulator emulator(dir, PKM_FOUR_CHAIN_CAN_CONFIG);
  Stack stack(PKM_FOUR_CHAIN_CAN_CONFIG);
  for (const char* n : {"supervisor", "estimator", "controller"}) stack.start(n);
  stack.start("gateway", {"--transport", emulator.bus()});
  auto logs = [&] { return stack.logs() + "----- emulator -----\n" + emulator.log(); };
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  const auto degradedOn = [&](const std::vector<int>& joints, msg::SupervisorState* s) {
    return stack.waitFor<msg::SupervisorState>(
        *stack.supervisor,
        [&](const auto& x) {
          return x.mode() == msg::MODE_DEGRADED &&
                 std::vector<int>(x.active_joints().begin(), x.active_joints().end()) == joints;
        },
        20s, s);
  };
  msg::SupervisorState s;
  EXPECT_EQ(emulator.command("fault 3 0x2310").rfind("ok", 0), 0U);
  ASSERT_TRUE(degradedOn({0, 1, 3}, &s)) << logs();
  EXPECT_EQ(emulator.command("fault 1 0x4310").rfind("ok", 0), 0U);
  ASSERT_TRUE(degradedOn({1, 3}, &s)) << logs();
  stack.trajectory->write(circle(81, 0.30, 0.0, 0.08, 1.0, 2.0));
  ASSERT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [](const auto& x) { return x.accepted_trajectory() == 81; }, 20s, &s))
      << s.reason() << "\n"
      << logs();
  ASSERT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [](const auto& c) { return c.trajectory_id() == 81; }, 60s))
      << logs();
  msg::ControllerStatus c;
  ASSERT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [](const auto& x) { return x.trajectory_id() == 0; }, 120s, &c))
      << logs();
  std::printf("four drives on CAN, theta1 and theta3 faulted: demo circle RMS %.3g mm\n",
              c.rms_error() * 1e3);
  EXPECT_GT(c.rms_error(), 0.0);
  EXPECT_LT(c.rms_error(), 1e-3);
  EXPECT_EQ(emulator.command("fault 2 0x2310").rfind("ok", 0), 0U);
  ASSERT_TRUE(stack.waitMode(msg::MODE_ESTOP, 20s, &s)) << logs();
  EXPECT_NE(std::string(s.reason()).find("fewer than 2 drives left"), std::string::npos)
      << s.reason();
}

// A bus that cannot carry the configured cycle: the gateway refuses at start-up, before it
// opens the bus, with one line giving the computed load (3 drives at 1 kHz: 810 bits per
// cycle in the worst case, on 500 kbit/s 162 % of a period; 617 Hz would fit).
TEST(DriveStack, ABusThatCannotCarryTheCycleIsRefusedAtStartUp) {
  const std::string yaml = DriveProcesses::dir() + "/slow-bus.yaml";
  {
    std::ifstream in(PKM_RIG_CAN_CONFIG);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find("bitrate: 1000000");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 16, "bitrate: 500000");
    std::ofstream(yaml) << text;
  }
  const auto r =
      runCommand(std::string(PKM_SIM_GATEWAY) + " --config " + yaml + " --dds-profiles " +
                 PKM_PROFILES + " --domain " + std::to_string(test::testDomain()) +
                 " --transport unix:" + DriveProcesses::dir() + "/no-such-bus");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string all = r.out + r.err;
  EXPECT_NE(all.find("drives_can: 3 drives at 1000 Hz need up to 810 bits per cycle"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("162.0% of 500000 bit/s"), std::string::npos) << all;
  EXPECT_NE(all.find("at most 617 Hz"), std::string::npos) << all;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// pkm launch can-sim: pkm itself starts the emulator, the CAN gateway and the rest, runs the
// demo circle through the CAN path, writes the report and stops every process cleanly.
TEST(DriveStack, LaunchCanSimRunsTheDemoThroughTheCanPath) {
  const std::string out = DriveProcesses::dir() + "/can-sim-demo";
  const int domain = test::testDomain();
  const auto r = runCommand(std::string(PKM_EXE) + " launch can-sim --lockstep --demo --out " +
                            out + " --domain " + std::to_string(domain) + " --ready-timeout 60");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("[emulator]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pkm-drive-gateway: lock-step mode"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[launch] demo passed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[launch] stopped: every service exited cleanly"), std::string::npos)
      << r.out;
  // The stop order: the emulator last, after the gateway (which disables the drives on a bus
  // still there), so a clean stop shows no ESTOP, no missing TPDO and no lost peer.
  const auto stopped = [&](const std::string& name) {
    return r.out.find("[launch] " + name + " stopped (");
  };
  for (const char* name : {"supervisor", "estimator", "controller", "gateway", "emulator"}) {
    EXPECT_NE(stopped(name), std::string::npos) << name << "\n" << r.out;
  }
  for (const char* name : {"supervisor", "estimator", "controller", "gateway"}) {
    EXPECT_LT(stopped(name), stopped("emulator")) << name << "\n" << r.out;
  }
  const std::size_t stop_at = r.out.find("[launch] demo passed");
  for (const char* spurious : {"no TPDO", "ESTOP", "heartbeat lost", "lost (liveliness)",
                               "CAN transport cannot send", "error"}) {
    EXPECT_EQ(r.out.find(spurious, stop_at), std::string::npos) << spurious << "\n" << r.out;
  }
  std::ifstream in(out + "/report.json");
  const auto report = nlohmann::json::parse(in);
  const double rms = report["tracking"]["rms_error_m"].get<double>();
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 1e-3);
}

}  // namespace
}  // namespace pkm::test
