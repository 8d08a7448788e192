#pragma once
// Helpers of the stack CLI tests: a DDS domain of this test process's own, child processes
// with their output read through pipes (pkm::process: poll, no sleeps), and waiting for a
// pid to be gone.

#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <vector>

#include "dds_fastdds_workaround.hpp"
#include "pkm/dds/participant.hpp"
#include "pkm/process/process.hpp"
#include "test_domain.hpp"

namespace pkm::test {

inline dds::ParticipantOptions testParticipant(const std::string& name) {
  stack_client::prebuildDdsTypes();  // before the first participant (dds_fastdds_workaround.hpp)
  dds::ParticipantOptions o;
  o.profiles_file = PKM_PROFILES;
  o.domain = testDomain();
  o.name = name;
  return o;
}

/// A child process with stdout and stderr on pipes (pkm::process), SIGKILLed and reaped on
/// destruction. env: "NAME=value" entries on top of this process's environment.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv, const std::vector<std::string>& env = {})
      : process_(options(argv, env)) {}

  pid_t pid() const { return process_.pid(); }
  const std::string& out() const { return process_.out(); }
  const std::string& err() const { return process_.err(); }

  /// Reads output until `needle` is in stdout or stderr (true) or EOF / the safety timeout.
  bool readUntil(const std::string& needle, std::chrono::milliseconds timeout) {
    return process_.readUntil(needle, timeout);
  }
  /// Reads stdout until `lines` complete lines are there.
  bool readLines(std::size_t lines, std::chrono::milliseconds timeout) {
    return process_.readLines(lines, timeout);
  }
  /// Reads output for at most `slice` (used to pace a test publisher while reading).
  void pumpFor(std::chrono::milliseconds slice) { process_.pumpFor(slice); }
  /// Reads all output to EOF and reaps the child; returns the waitpid status (-1 on timeout).
  int wait(std::chrono::milliseconds timeout) { return process_.wait(timeout).value_or(-1); }

 private:
  static process::Options options(const std::vector<std::string>& argv,
                                  const std::vector<std::string>& env) {
    process::Options o;
    o.argv = argv;
    o.env = env;
    return o;
  }
  process::Process process_;
};

/// Waits (poll on a pidfd, no sleeps) until the process is gone; true if it is.
inline bool waitGone(pid_t pid, std::chrono::milliseconds timeout) {
  const int fd = static_cast<int>(syscall(SYS_pidfd_open, pid, 0));
  if (fd < 0) return errno == ESRCH;
  pollfd p{fd, POLLIN, 0};
  const int n = poll(&p, 1, static_cast<int>(timeout.count()));
  close(fd);
  return n == 1;
}

}  // namespace pkm::test
