#pragma once
// The interoperability tests run in a network namespace of their own: loopback plus one veth
// interface with a link-local address and multicast (the house rule: no other address), so
// that Fast DDS and Cyclone DDS both discover over default, multicast settings, and no other
// stack on this host is seen. Fast DDS 2.9 drops a remote participant's 127.0.0.1 locators
// unless its GUID says it is on the same host (a Cyclone participant's does not), so loopback
// alone is not enough. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN), as CI has.

#include <sched.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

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

/// The main of a test binary whose tests run in a private network: InitGoogleTest, then
/// enterPrivateNetwork (not for listing the tests: gtest_discover_tests at build time needs no
/// network), then RUN_ALL_TESTS; exit 1 with the reason if the network cannot be set up.
inline int runAllTestsInPrivateNetwork(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const std::string network =
      ::testing::GTEST_FLAG(list_tests) ? std::string() : enterPrivateNetwork();
  if (!network.empty()) {
    std::fprintf(stderr, "%s\n", network.c_str());
    return 1;
  }
  return RUN_ALL_TESTS();
}

}  // namespace pkm::test
