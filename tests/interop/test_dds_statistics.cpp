// Fast DDS statistics of the running stack (issue 13): with --dds-statistics every service
// publishes the _fastdds_statistics_* topics that Fast DDS Monitor reads. This test reads them
// as such a tool does, with Fast DDS's statistics types, and finds the history-to-history
// latency of pkm/drive_command (the controller's writer -> the gateway's or the supervisor's
// reader), in lock-step and in real time, on the shipped profiles (best-effort drive_command;
// Fast DDS reports history latency on best-effort readers too). The statistics writers take
// deploy/dds/pkm-profiles.xml's GENERIC_STATISTICS_PROFILE; with Fast DDS's own default
// (pull mode, keep-last 10 per writer -> reader pair) a 1 kHz pair's samples were gone before
// a monitor's request reached them, and this test failed in 3 of 18 runs (60 s without one).
// The monitor (statistics_monitor.hpp) reads with best-effort readers without an instance
// limit: with Fast DDS's recommended reliable reader it failed when it matched the
// services' statistics writers late (once in CI; 3 of 3 tries 20 s after start here, though
// 3 of 3 passed 1000 cycles after READY: how late is too late is not pinned down).

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <thread>

#include "private_network.hpp"
#include "stack_harness.hpp"
#include "statistics_monitor.hpp"

namespace pkm::test {
namespace {

class StackStatistics : public ::testing::TestWithParam<bool> {};  // lock-step?

TEST_P(StackStatistics, ReportsTheDriveCommandHistoryLatency) {
  Stack stack(PKM_RIG_CONFIG, GetParam());
  stack.setCommonArgs({"--dds-statistics"});
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();

  // The monitor's readers are best effort (statistics_monitor.hpp says why). Wait (bounded)
  // for a latency sample of a drive_command writer -> reader pair whose endpoints discovery
  // has named.
  StatisticsMonitor monitor(stack.domain(), "statistics-monitor-test", false);
  ASSERT_TRUE(monitor.error().empty()) << monitor.error();
  const auto until = std::chrono::steady_clock::now() + 30s;
  LatencyPair found;
  std::map<std::string, LatencyPair> pairs;
  while (found.samples == 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);  // polling the monitor's state, not synchronisation
    pairs = monitor.pairs();
    for (const auto& [key, p] : pairs) {
      if (p.writer_topic == "pkm/drive_command" && p.reader_topic == "pkm/drive_command") {
        found = p;
        break;
      }
    }
  }
  std::string heard;
  for (const auto& [key, p] : pairs) {
    heard += "\n  " + p.reader_participant + ": " +
             (p.writer_topic.empty() ? "?" : p.writer_topic) + " -> " +
             (p.reader_topic.empty() ? "?" : p.reader_topic) + ", " + std::to_string(p.samples) +
             " samples";
  }
  ASSERT_GT(found.samples, 0) << "no history latency of pkm/drive_command on "
                              << eprosima::fastdds::statistics::HISTORY_LATENCY_TOPIC
                              << " within 30 s; pairs heard:" << heard << "\n"
                              << stack.logs();
  EXPECT_TRUE(std::isfinite(found.last_ns));
  EXPECT_GT(found.last_ns, 0.0f);
  std::printf(
      "statistics (%s): pkm/drive_command history-to-history latency %.0f ns (reader %s), "
      "first after %.2f s; pairs heard:%s\n",
      GetParam() ? "lock-step" : "real time", static_cast<double>(found.last_ns),
      found.reader_participant.c_str(), found.first_s, heard.c_str());
}

INSTANTIATE_TEST_SUITE_P(Modes, StackStatistics, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return std::string(i.param ? "LockStep" : "RealTime");
                         });

}  // namespace
}  // namespace pkm::test

int main(int argc, char** argv) {
  return pkm::test::runAllTestsInPrivateNetwork(argc, argv);
}
