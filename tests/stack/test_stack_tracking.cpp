// The full stack (four processes, real DDS, lock-step) tracks the demo circle.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

#include "run_command.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

// RMS error of the circle run through the stack: the controller's figure over the motion.
}  // namespace

double runCircle(Stack& stack, std::uint32_t id, double frequency, double duration) {
  stack.trajectory->write(circle(id, 0.30, 0.0, 0.08, frequency, duration));
  msg::SupervisorState s;
  EXPECT_TRUE(stack.waitFor<msg::SupervisorState>(
      *stack.supervisor, [&](const auto& x) { return x.accepted_trajectory() == id; }, 10s, &s))
      << stack.logs();
  // Wait for the controller to start it, then to finish it.
  msg::ControllerStatus c;
  EXPECT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [&](const auto& x) { return x.trajectory_id() == id; }, 60s))
      << stack.logs();
  EXPECT_TRUE(stack.waitFor<msg::ControllerStatus>(
      *stack.controller, [&](const auto& x) { return x.trajectory_id() == 0; }, 120s, &c))
      << stack.logs();
  return c.rms_error();
}

namespace {

// The demo circle through the running stack, against the same circle closed in one process
// (pkm track) with the same plant and controller: `plant` is pkm track's --plant ("" for its
// default, the model plant).
void tracksTheDemoCircleWithinTwiceTheSingleProcessError(Stack& stack, const std::string& plant) {
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  msg::DriveStatus before, after;
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [](const auto&) { return true; }, 10s, &before));
  const double rms = runCircle(stack, 1, 1.0, 3.0);
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status, [&](const auto& d) { return d.cycles() > before.cycles() + 3000; }, 10s,
      &after));
  // Lock-step: every cycle of the run had its command (a lost sample, or a command the gateway
  // rejected, would be a late cycle) and the watchdog never fired.
  EXPECT_EQ(after.late_cycles(), before.late_cycles()) << stack.logs();
  EXPECT_EQ(after.watchdog_trips(), before.watchdog_trips());
  EXPECT_EQ(after.rejected_commands(), before.rejected_commands());
  std::printf("stack (%s plant): RMS tracking error %.3g m over the 1 Hz circle\n",
              plant.empty() ? "model" : plant.c_str(), rms);
  const auto r = runCommand(std::string(PKM_EXE) + " track --config " + PKM_RIG_CONFIG +
                            " --controller computed-torque --trajectory circle --center 0.30,0.0"
                            " --radius 0.08 --frequency 1 --duration 3" +
                            (plant.empty() ? "" : " --plant " + plant) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double single = nlohmann::json::parse(r.out)["rms_error"].get<double>();
  ::testing::Test::RecordProperty("stack_rms_error", std::to_string(rms));
  ::testing::Test::RecordProperty("single_process_rms_error", std::to_string(single));
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 2.0 * single) << "stack " << rms << " m vs single process " << single << " m";
  EXPECT_LT(rms, 1e-3);  // and small in absolute terms
}

TEST(Stack, TracksTheDemoCircleWithinTwiceTheSingleProcessError) {
  Stack stack;
  stack.startAll();
  tracksTheDemoCircleWithinTwiceTheSingleProcessError(stack, "");
}

// The same demo circle with MuJoCo as the plant behind the sim gateway (--plant mujoco): the
// controller and estimator work on the project's model, the plant is MuJoCo built from the
// same config.
TEST(Stack, TracksTheDemoCircleOnTheMujocoPlant) {
  Stack stack;
  for (const char* n : {"supervisor", "estimator", "controller"}) stack.start(n);
  stack.start("gateway", {"--plant", "mujoco"});
  tracksTheDemoCircleWithinTwiceTheSingleProcessError(stack, "mujoco");
  EXPECT_NE(stack.logs().find("mujoco plant"), std::string::npos) << stack.logs();
}

}  // namespace
}  // namespace pkm::test
