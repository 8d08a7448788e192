// pkm::process CPU lists and affinity against the kernel's own account: /proc's
// Cpus_allowed_list (the kernel's formatting of the same set, not ours) for this process and
// for a thread made after pinning; whether SCHED_FIFO is granted against chrt's (util-linux).

#include "pkm/process/cpus.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "lose_realtime.hpp"
#include "proc_status.hpp"

namespace pkm::process {
namespace {

using test::cpusAllowedList;

std::string refusal(const std::string& text) {
  try {
    parseCpuList(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CpuList, ReadsWhatTasksetWrites) {
  EXPECT_EQ(parseCpuList("1"), (std::vector<int>{1}));
  EXPECT_EQ(parseCpuList("0,2-3"), (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(parseCpuList("3,1,1-2"), (std::vector<int>{1, 2, 3}));  // sorted, no repeats
  EXPECT_EQ(parseCpuList("5-5"), (std::vector<int>{5}));
  EXPECT_EQ(formatCpuList({0, 2, 3}), "0,2-3");
  EXPECT_EQ(formatCpuList({1}), "1");
  EXPECT_EQ(formatCpuList({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  EXPECT_EQ(formatCpuList({}), "");
  for (const char* text : {"0", "1-3", "0,2,4-6", "0-1,3"}) {
    EXPECT_EQ(formatCpuList(parseCpuList(text)), text);
  }
}

TEST(CpuList, RefusesInOneLineNamingTheBadPart) {
  EXPECT_EQ(refusal(""), "an empty CPU list");
  EXPECT_EQ(refusal("x"), "'x' is not a CPU number or range N-M");
  EXPECT_EQ(refusal("1,"), "'' is not a CPU number or range N-M");
  EXPECT_EQ(refusal("0,1-x"), "'1-x' is not a CPU number or range N-M");
  EXPECT_EQ(refusal("-1"), "'-1' is not a CPU number or range N-M");
  EXPECT_EQ(refusal("1 "), "'1 ' is not a CPU number or range N-M");
  EXPECT_EQ(refusal("3-1"), "'3-1' is a range that ends before it starts");
  EXPECT_NE(refusal("99999").find("CPU 99999 is beyond"), std::string::npos) << refusal("99999");
}

TEST(Cpus, AllowedIsTheKernelsOwnList) {
  const std::vector<int> allowed = allowedCpus();
  ASSERT_FALSE(allowed.empty());
  EXPECT_EQ(formatCpuList(allowed), cpusAllowedList("/proc/self/status"));
}

TEST(Cpus, NotAllowedAreThoseOutsideTheKernelsList) {
  const std::vector<int> allowed = allowedCpus();
  ASSERT_FALSE(allowed.empty());
  EXPECT_TRUE(notAllowed(allowed).empty());
  const int beyond = allowed.back() + 1;
  EXPECT_EQ(notAllowed({allowed.front(), beyond}), std::vector<int>{beyond});
  EXPECT_TRUE(notAllowed({}).empty());
}

TEST(Cpus, LastCpusAreTheHighestOnes) {
  const std::vector<int> allowed = allowedCpus();
  ASSERT_FALSE(allowed.empty());
  EXPECT_EQ(lastCpus(1), (std::vector<std::vector<int>>{{allowed.back()}}));
  EXPECT_TRUE(lastCpus(static_cast<int>(allowed.size()) + 1).empty());
  EXPECT_TRUE(lastCpus(0).empty());
  if (allowed.size() >= 2) {
    EXPECT_EQ(lastCpus(2),
              (std::vector<std::vector<int>>{{allowed[allowed.size() - 2]}, {allowed.back()}}));
  }
}

// On a thread of its own, so that the test runner's threads keep every CPU: pinned to one
// CPU, that thread and the one it makes afterwards are on that CPU only, as the kernel says.
TEST(Cpus, PinningHoldsForEveryThreadMadeAfterIt) {
  const std::vector<int> allowed = allowedCpus();
  ASSERT_FALSE(allowed.empty());
  const int cpu = allowed.back();
  int rc = -1;
  std::string self, child;
  std::thread([&] {
    rc = pinTo({cpu});
    self = cpusAllowedList("/proc/thread-self/status");
    std::thread([&] { child = cpusAllowedList("/proc/thread-self/status"); }).join();
  }).join();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(self, std::to_string(cpu));
  EXPECT_EQ(child, std::to_string(cpu));
  EXPECT_EQ(cpusAllowedList("/proc/thread-self/status"), formatCpuList(allowed));  // untouched
}

TEST(Cpus, PinningToNoUsableCpuIsRefused) {
  const int beyond = allowedCpus().back() + 1;  // not one this process may use
  int rc = -1;
  std::string after;
  std::thread([&] {
    rc = pinTo({beyond});
    after = cpusAllowedList("/proc/thread-self/status");
  }).join();
  EXPECT_EQ(rc, EINVAL);
  EXPECT_EQ(after, formatCpuList(allowedCpus()));  // nothing changed
  EXPECT_EQ(pinTo({-1}), EINVAL);
}

TEST(SchedFifo, RefusalAgreesWithChrt) {
  EXPECT_EQ(schedFifoRefusal(80) == 0, test::chrtGranted());
  EXPECT_EQ(cpusAllowedList("/proc/thread-self/status"), formatCpuList(allowedCpus()));
  sched_param mine{};
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);  // the probe leaves the caller as it was
  EXPECT_EQ(sched_getparam(0, &mine), 0);
  EXPECT_EQ(mine.sched_priority, 0);
  EXPECT_EQ(schedFifoRefusal(0), EINVAL);
  EXPECT_EQ(schedFifoRefusal(100), EINVAL);
}

// In a child that has lost real-time scheduling: refused with EPERM, as chrt is there.
TEST(SchedFifo, RefusedWithoutCapSysNiceOrRtprio) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (!test::loseRealtime()) _exit(10);
    const int refusal = schedFifoRefusal(80);
    _exit(refusal != EPERM ? 11 : test::chrtGranted() ? 12 : 0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "10: could not drop CAP_SYS_NICE / RLIMIT_RTPRIO, 11: the probe did not say EPERM, "
         "12: chrt was granted SCHED_FIFO";
}

}  // namespace
}  // namespace pkm::process
