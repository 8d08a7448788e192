#pragma once
// The children of a process as /proc says (pid -> state letter, 'Z' for a zombie), read
// without pkm::process, so that tests can judge the library by it.

#include <sys/types.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <system_error>

namespace pkm::test {

inline std::map<pid_t, char> childrenOf(pid_t parent) {
  std::map<pid_t, char> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');  // the command name may hold spaces and parentheses
    if (close == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %d", &state, &ppid) == 2 && ppid == parent) {
      out[static_cast<pid_t>(std::stoi(name))] = state;
    }
  }
  return out;
}

}  // namespace pkm::test
