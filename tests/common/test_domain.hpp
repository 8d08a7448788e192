#pragma once
// The DDS domain of one test process: one that no other test process on this machine holds at
// the same time. ctest runs tests in parallel, and domains chosen from the pid alone could meet
// (the stack harness's, the DDS layer test's and the gateway node test's ranges overlapped):
// two tests on one domain hear each other's samples. A domain of 20..232 (Fast DDS's highest
// with its default ports) whose lock file this process can flock, the search starting at one
// the pid picks (so that a test does not take the domain the test before it has just left);
// the lock is held until the process exits (the kernel lets go of a killed one's). Its
// children get the domain by --domain.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

namespace pkm::test {

inline int testDomain() {
  static const int domain = [] {
    constexpr int kFirst = 20, kCount = 213;
    for (int i = 0; i < kCount; ++i) {
      const int d = kFirst + static_cast<int>((getpid() + i) % kCount);
      const std::string path = "/tmp/pkm-test-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open
      if (fd >= 0) close(fd);
    }
    return kFirst + static_cast<int>(getpid() % kCount);  // every lock taken: the pid's own
  }();
  return domain;
}

}  // namespace pkm::test
