// The first trajectory after start-up always runs: a freshly started stack, `pkm enable` and
// `pkm circle --wait` at once, as a new user types them, twenty times in a row. The CLI is a
// fresh participant each time; before the fix it decided "no controller" from whether its
// ControllerStatus reader had matched by the supervisor's verdict, and lost about one circle
// in three ("cannot follow trajectory N: no controller reports it in pkm/controller_status").

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

std::string cli(const Stack& stack, const std::string& verb) {
  return std::string(PKM_EXE) + " " + verb + " --domain " + std::to_string(stack.domain()) +
         " --dds-profiles " + PKM_PROFILES;
}

TEST(StackFirstTrajectory, EveryFirstCircleOfAFreshStackRuns) {
  constexpr int kRuns = 20;
  int ran = 0;
  for (int run = 1; run <= kRuns; ++run) {
    Stack stack;
    stack.startAll();
    // No wait for READY in between: enable waits for the supervisor itself (bounded).
    const auto enable = runCommand(cli(stack, "enable --timeout 30"));
    ASSERT_EQ(enable.exit_code, 0) << "run " << run << ": " << enable.err << stack.logs();
    const auto circle = runCommand(cli(stack,
                                       "circle --center 0.30,0.0 --radius 0.05 --frequency 2 "
                                       "--duration 0.5 --wait --json --timeout 30"));
    ASSERT_EQ(circle.exit_code, 0) << "run " << run << ": " << circle.err << stack.logs();
    const auto j = nlohmann::json::parse(circle.out);
    EXPECT_TRUE(j["accepted"].get<bool>()) << "run " << run;
    EXPECT_TRUE(j["controller_started"].get<bool>()) << "run " << run;
    EXPECT_TRUE(j["finished"].get<bool>()) << "run " << run << ": " << circle.out;
    // It moved the arm along the circle: the controller reported the motion.
    EXPECT_GT(j["tracking"]["samples"].get<int>(), 10) << "run " << run;
    EXPECT_LT(j["tracking"]["rms_error"].get<double>(), 1e-3) << "run " << run;
    ++ran;
  }
  EXPECT_EQ(ran, kRuns);
}

}  // namespace
}  // namespace pkm::test
