#include "launch_binaries.hpp"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

namespace pkm::cli {

namespace fs = std::filesystem;

const std::vector<ServiceBinary>& simServices() {
  static const std::vector<ServiceBinary> s = {
      {"gateway", "pkm-sim-gateway", "sim-gateway"},
      {"estimator", "pkm-estimator", "estimator"},
      {"controller", "pkm-controller", "controller"},
      {"supervisor", "pkm-supervisor", "supervisor"},
  };
  return s;
}

const std::vector<ServiceBinary>& canSimServices() {
  static const std::vector<ServiceBinary> s = {
      {"emulator", "pkm-drive-emulator", "drive-emulator"},
      {"gateway", "pkm-drive-gateway", "drive-gateway"},
      {"estimator", "pkm-estimator", "estimator"},
      {"controller", "pkm-controller", "controller"},
      {"supervisor", "pkm-supervisor", "supervisor"},
  };
  return s;
}

std::string selfDirectory() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe to find the service executables");
  return self.parent_path().string();
}

std::string resolveServiceBinary(const ServiceBinary& s, const std::string& bin_dir) {
  std::vector<fs::path> tried;
  if (!bin_dir.empty()) {
    tried.push_back(fs::path(bin_dir) / s.executable);
  } else {
    const fs::path self = selfDirectory();
    tried.push_back(self.parent_path() / s.folder / s.executable);
    tried.push_back(self / s.executable);
  }
  for (const auto& p : tried) {
    if (access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) return fs::absolute(p).string();
  }
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "" : ", ") + p.lexically_normal().string();
  throw std::runtime_error("cannot find the " + s.name + " executable " + s.executable +
                           " (tried " + list + "; build it, or give --bin-dir DIR)");
}

}  // namespace pkm::cli
