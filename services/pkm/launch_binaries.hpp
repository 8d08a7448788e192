#pragma once
// Where `pkm launch` finds the service executables.

#include <string>
#include <vector>

namespace pkm::cli {

struct ServiceBinary {
  std::string name;        ///< "gateway" (the log prefix)
  std::string executable;  ///< "pkm-sim-gateway"
  std::string folder;      ///< "sim-gateway" (services/<folder>/ in the source / build tree)
};

/// The four services of `pkm launch sim`, in start order.
const std::vector<ServiceBinary>& simServices();
/// The five processes of `pkm launch can-sim`, in start order: the drive emulator (the CAN
/// bus and the drives), the CAN drive gateway, then the rest as in simServices().
const std::vector<ServiceBinary>& canSimServices();

/// The directory of the running pkm executable (/proc/self/exe).
std::string selfDirectory();

/// The path of the service's executable: in bin_dir if given (--bin-dir / $PKM_BIN_DIR),
/// else <dir of pkm>/../<folder>/<executable> (build tree), else <dir of pkm>/<executable>
/// (installed side by side). Throws std::runtime_error listing every path tried.
std::string resolveServiceBinary(const ServiceBinary& s, const std::string& bin_dir);

}  // namespace pkm::cli
