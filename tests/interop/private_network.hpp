#pragma once
// The interoperability tests run in a network namespace of their own: loopback plus one veth
// interface with a link-local address and multicast (the house rule: no other address), so
// that Fast DDS and Cyclone DDS both discover over default, multicast settings, and no other
// stack on this host is seen. Fast DDS 2.9 drops a remote participant's 127.0.0.1 locators
// unless its GUID says it is on the same host (a Cyclone participant's does not), so loopback
// alone is not enough. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN), as CI has.

#include <sched.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

namespace pkm::test {

/// Empty on success, else why the namespace could not be set up. Call before any thread or
/// DDS participant exists (main); the services the test starts inherit the namespace.
inline std::string enterPrivateNetwork() {
  if (unshare(CLONE_NEWNET) != 0) {
    return std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno) +
           " (the interoperability tests need root for a private network namespace)";
  }
  const char* setup =
      "ip link set lo up && ip link add pkm0 type veth peer name pkm1 && "
      "ip addr add 169.254.13.1/16 dev pkm0 && ip link set pkm1 up && "
      "ip link set pkm0 multicast on up && ip route add 224.0.0.0/4 dev pkm0";
  if (std::system(setup) != 0) return std::string("network namespace setup failed: ") + setup;
  return {};
}

}  // namespace pkm::test
