// --cpus on the real services: every thread of each process, Fast DDS's own included, on the
// CPUs asked for, as the kernel says (/proc/<pid>/task/<tid>/status, Cpus_allowed_list).

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "pkm/process/cpus.hpp"
#include "proc_status.hpp"
#include "stack_harness.hpp"

namespace pkm {
namespace {

using namespace std::chrono_literals;

// Every thread's Cpus_allowed_list of process `pid`, by thread id.
std::vector<std::pair<std::string, std::string>> threadCpus(pid_t pid) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    out.emplace_back(task.path().filename().string(),
                     test::cpusAllowedList((task.path() / "status").string()));
  }
  return out;
}

TEST(StackPlacement, EveryThreadOfEveryServiceRunsWhereItsCpusSay) {
  const std::vector<int> allowed = process::allowedCpus();
  ASSERT_FALSE(allowed.empty());
  const std::string cpu = std::to_string(allowed.back());
  test::Stack stack;
  for (const char* name : {"supervisor", "estimator", "controller", "gateway"}) {
    stack.start(name, {"--cpus", cpu});
  }
  // Up once each has matched the harness: the gateway's drive_status, the controller's status,
  // the supervisor's state and the estimator's ee_state writer (its participant's threads
  // exist by then).
  const auto up = [&] {
    return stack.drive_status->status().matched.load() > 0 &&
           stack.controller->status().matched.load() > 0 &&
           stack.supervisor->status().matched.load() > 0 &&
           stack.ee_state->status().matched.load() > 0;
  };
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (!up() && std::chrono::steady_clock::now() < until) stack.drive_status->wait(50ms);
  ASSERT_TRUE(up()) << stack.logs();
  for (const char* name : {"supervisor", "estimator", "controller", "gateway"}) {
    const auto threads = threadCpus(stack.pid(name));
    EXPECT_GT(threads.size(), 3u) << name;  // the cycle's and Fast DDS's
    for (const auto& [tid, list] : threads) {
      EXPECT_EQ(list, cpu) << name << " thread " << tid;
    }
  }
  EXPECT_NE(stack.logs().find("pkm-estimator: CPUs " + cpu + " (every thread)"), std::string::npos)
      << stack.logs();
}

}  // namespace
}  // namespace pkm
