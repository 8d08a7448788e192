#pragma once
// The DDS domain of one test process: one that no other test process on this machine holds at
// the same time. ctest runs tests in parallel, and a domain chosen from the pid alone was
// shared now and then by two of them: a gateway then heard another test's supervisor, and a
// kill -9'd supervisor stayed alive for it for 30 s. The first domain of 20..232 (Fast DDS's
// highest with its default ports) whose lock file this process can flock; the lock is held
// until the process exits (the kernel lets go of a killed one's). Its children get the domain
// by --domain.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

namespace pkm::test {

inline int testDomain() {
  static const int domain = [] {
    for (int d = 20; d <= 232; ++d) {
      const std::string path = "/tmp/pkm-test-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open
      if (fd >= 0) close(fd);
    }
    return 20 + static_cast<int>(getpid() % 213);  // every lock taken: as before
  }();
  return domain;
}

}  // namespace pkm::test
