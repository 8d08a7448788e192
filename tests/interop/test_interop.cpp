// Other DDS implementations and Fast DDS's own generic tools see the running stack (issue 13):
// a Cyclone DDS subscriber and publisher built from idl/ with Cyclone's idlc, and a Fast DDS
// tool that has no pkm types compiled in. The stack is the real four processes in lock-step.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "private_network.hpp"
#include "run_command.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

// "topic key=value key=value ..." lines as written by cyclone_probe / fastdds_dynamic_probe.
using Fields = std::map<std::string, std::string>;
std::multimap<std::string, Fields> readLines(const std::string& file) {
  std::multimap<std::string, Fields> lines;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string topic, kv;
    words >> topic;
    Fields f;
    while (words >> kv) {
      const auto eq = kv.find('=');
      if (eq != std::string::npos) f[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    lines.emplace(topic, f);
  }
  return lines;
}

std::string doubles(const std::vector<double>& v) {
  std::string s;
  char buf[64];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", v[i]);
    s += buf;
  }
  return s;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Collects the ee_state samples the stack publishes, as pkm's own compiled-type reader sees
// them, while a foreign tool runs; cycle -> sample.
class EeStateCollector {
 public:
  explicit EeStateCollector(Stack& stack)
      : thread_([this, &stack] {
          msg::EndEffectorState s;
          while (!stop_) {
            stack.ee_state->wait(50ms);
            while (stack.ee_state->take(s)) seen_[s.stamp().cycle()] = s;
          }
        }) {}
  ~EeStateCollector() { stop(); }
  const std::map<std::uint64_t, msg::EndEffectorState>& stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return seen_;
  }

 private:
  std::atomic<bool> stop_{false};
  std::map<std::uint64_t, msg::EndEffectorState> seen_;
  std::thread thread_;
};

// Every ee_state line of a foreign tool whose cycle pkm's reader also saw has the same values,
// field by field (17 significant digits: the text round-trips the double).
int compareEeStates(const std::multimap<std::string, Fields>& lines,
                    const std::map<std::uint64_t, msg::EndEffectorState>& ours) {
  int compared = 0;
  const auto [first, last] = lines.equal_range("ee_state");
  for (auto it = first; it != last; ++it) {
    const Fields& f = it->second;
    const auto o = ours.find(std::stoull(f.at("cycle")));
    if (o == ours.end()) continue;
    const msg::EndEffectorState& s = o->second;
    EXPECT_EQ(f.at("time_ns"), std::to_string(s.stamp().time_ns()));
    EXPECT_EQ(f.at("valid"), s.valid() ? "1" : "0");
    EXPECT_EQ(f.at("x"), number(s.x()));
    EXPECT_EQ(f.at("y"), number(s.y()));
    EXPECT_EQ(f.at("vx"), number(s.vx()));
    EXPECT_EQ(f.at("vy"), number(s.vy()));
    EXPECT_EQ(f.at("theta"), doubles(s.theta()));
    EXPECT_EQ(f.at("theta_dot"), doubles(s.theta_dot()));
    EXPECT_EQ(f.at("residual"), number(s.residual()));
    EXPECT_EQ(f.at("sigma_min"), number(s.sigma_min()));
    EXPECT_EQ(f.at("condition"), number(s.condition()));
    ++compared;
  }
  return compared;
}

TEST(Interop, CycloneSubscriberReceivesEveryCyclicTopicOfTheStack) {
  Stack stack;
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  const std::string out = "/tmp/pkm-cyclone-sub-" + std::to_string(getpid()) + ".txt";
  EeStateCollector collector(stack);
  // 20 samples of every topic: 2 s of the 10 Hz ones (drive_status, supervisor heartbeat).
  const auto r = runCommand(std::string(PKM_CYCLONE_PROBE) + " sub " +
                            std::to_string(stack.domain()) + " 20 60 " + out);
  const auto& ours = collector.stop();
  ASSERT_EQ(r.exit_code, 0) << r.err << stack.logs();
  const auto lines = readLines(out);
  for (const char* t : {"joint_state", "ee_state", "drive_command", "drive_status",
                        "supervisor_state", "singularity", "controller_status"}) {
    EXPECT_GE(lines.count(t), 20u) << t;
  }
  // Decoded, not only received: the rig's three drives, six ambient angles, the mode.
  const auto js = lines.find("joint_state")->second;
  EXPECT_EQ(js.at("joint"), "0,1,2");
  EXPECT_EQ(std::count(js.at("position").begin(), js.at("position").end(), ','), 2);
  EXPECT_EQ(lines.find("drive_command")->second.at("joint"), "0,1,2");
  EXPECT_EQ(lines.find("supervisor_state")->second.at("mode"),
            std::to_string(static_cast<int>(msg::MODE_READY)));
  const int compared = compareEeStates(lines, ours);
  EXPECT_GE(compared, 10) << "ee_state cycles seen by both Cyclone and pkm's reader";
  std::remove(out.c_str());
}

TEST(Interop, SupervisorAndGatewayObeyACycloneOperator) {
  Stack stack;
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  const auto send = [&](msg::OperatorAction a, int seq) {
    // Two readers: the supervisor's and the gateway's.
    return runCommand(std::string(PKM_CYCLONE_PROBE) + " pub " + std::to_string(stack.domain()) +
                      " " + std::to_string(static_cast<int>(a)) + " " + std::to_string(seq) +
                      " 2 30");
  };
  auto r = send(msg::OPERATOR_ENABLE, 1);
  ASSERT_EQ(r.exit_code, 0) << r.err << stack.logs();
  EXPECT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status,
      [](const msg::DriveStatus& d) {
        return !d.state().empty() && std::all_of(d.state().begin(), d.state().end(),
                                                 [](auto s) { return s == msg::DRIVE_ENABLED; });
      },
      10s))
      << "the gateway did not enable the drives on Cyclone's ENABLE\n"
      << stack.logs();
  r = send(msg::OPERATOR_ESTOP, 2);
  ASSERT_EQ(r.exit_code, 0) << r.err << stack.logs();
  msg::SupervisorState s;
  ASSERT_TRUE(stack.waitMode(msg::MODE_ESTOP, 10s, &s)) << stack.logs();
  EXPECT_EQ(s.reason(), "operator emergency stop");
  r = send(msg::OPERATOR_RESET, 3);
  ASSERT_EQ(r.exit_code, 0) << r.err << stack.logs();
  EXPECT_TRUE(stack.waitMode(msg::MODE_READY, 10s)) << stack.logs();
}

// A Fast DDS tool without pkm's types (Fast DDS Monitor, a spy) discovers the whole stack
// and lives: discovery carries type names only. With TypeObjects in discovery it segfaults.
TEST(Interop, FastDdsToolWithoutPkmTypesDiscoversTheStack) {
  Stack stack;
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  std::string topics;
  for (const char* t :
       {dds::kJointStateTopic, dds::kEeStateTopic, dds::kDriveCommandTopic, dds::kDriveStatusTopic,
        dds::kTrajectoryTopic, dds::kSupervisorStateTopic, dds::kSingularityTopic,
        dds::kOperatorCommandTopic, dds::kControllerStatusTopic}) {
    topics += std::string(" ") + t;
  }
  const auto r = runCommand(std::string(PKM_TYPELESS_PROBE) + " " + std::to_string(stack.domain()) +
                            " " + PKM_PROFILES + " 30" + topics);
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
}

}  // namespace
}  // namespace pkm::test

int main(int argc, char** argv) {
  return pkm::test::runAllTestsInPrivateNetwork(argc, argv);
}
