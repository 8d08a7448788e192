#pragma once
// What the kernel says of a process or thread in a /proc .../status file.

#include <fstream>
#include <string>

namespace pkm::test {

/// The Cpus_allowed_list of a status file (/proc/self/status, /proc/thread-self/status,
/// /proc/PID/task/TID/status): the kernel's own formatting of the CPU set ("0-1", "3",
/// "0,2-3"); "" if the file or the line is missing.
inline std::string cpusAllowedList(const std::string& status_path) {
  std::ifstream in(status_path);
  const std::string key = "Cpus_allowed_list:";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) == 0) {
      const std::size_t v = line.find_first_not_of(" \t", key.size());
      return v == std::string::npos ? "" : line.substr(v);
    }
  }
  return "";
}

}  // namespace pkm::test
