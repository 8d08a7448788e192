#include "pkm/dds/shm_cleanup.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "pkm/process/process.hpp"

namespace pkm::dds {

KilledCleanup cleanAfterKill(const std::vector<pid_t>& killed) {
  KilledCleanup r;
  try {
    const std::string fastdds = process::findExecutable("fastdds");
    process::Options o;
    o.argv = {fastdds.empty() ? "fastdds" : fastdds, "shm", "clean"};
    process::Process p(std::move(o));
    auto status = p.wait(std::chrono::seconds(30));
    if (!status) status = p.kill9();
    r.shm_cleaned = WIFEXITED(*status) && WEXITSTATUS(*status) == 0;
    r.shm_clean_status = process::describeStatus(*status);
  } catch (const std::exception&) {
    r.shm_clean_status = "fork failed";
  }
  r.data_sharing_removed = removeDataSharingSegments(killed);
  return r;
}

// Segment names: fast_datasharing_<writer GUID prefix>_<entity>; bytes 4-5 of the prefix
// are the low 16 bits of the pid, little-endian.
int removeDataSharingSegments(const std::vector<pid_t>& killed) {
  namespace fs = std::filesystem;
  std::vector<std::string> candidates;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    const std::string tag = "fast_datasharing_";
    if (name.rfind(tag, 0) != 0) continue;
    unsigned b[6] = {};
    if (std::sscanf(name.c_str() + tag.size(), "%2x.%2x.%2x.%2x.%2x.%2x", &b[0], &b[1], &b[2],
                    &b[3], &b[4], &b[5]) != 6) {
      continue;
    }
    const unsigned pid16 = b[4] | (b[5] << 8);
    for (pid_t p : killed) {
      if ((static_cast<unsigned>(p) & 0xffffu) == pid16) candidates.push_back(name);
    }
  }
  if (candidates.empty()) return 0;
  std::set<std::string> mapped;
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    std::ifstream maps(proc.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const auto at = line.find("/dev/shm/fast_datasharing_");
      if (at != std::string::npos) mapped.insert(line.substr(at + 9));
    }
  }
  int removed = 0;
  for (const auto& name : candidates) {
    if (!mapped.contains(name) && fs::remove(fs::path("/dev/shm") / name, ec)) ++removed;
  }
  return removed;
}

}  // namespace pkm::dds
