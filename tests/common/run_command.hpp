#pragma once
// Runs a command line (through /bin/sh) and captures its exit code, stdout and stderr. For
// shell command lines (quoting, pipes, redirections) only; a test that starts a process and
// talks to it, kills it or waits on it with a timeout uses pkm::process (libs/process).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace pkm::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline CommandResult runCommand(const std::string& command) {
  char path[] = "/tmp/pkm-test-stderr-XXXXXX";
  const int fd = mkstemp(path);
  if (fd >= 0) close(fd);
  CommandResult r;
  const std::string full = command + " 2>" + path;
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  std::remove(path);
  return r;
}

}  // namespace pkm::test
