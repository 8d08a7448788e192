# The stack split over three hosts (network namespaces on a bridge, link-local addresses).
# Real processes, real DDS, iptables. Needs root and network namespaces; skipped with the
# reason (exit 77) where the kernel refuses them. Select them with `ctest -L multihost`.
# Each test first runs the one-host stack, the reference of its tracking bound (2x). Serial:
# the real-time cases judge tracking and late cycles, which a loaded machine spoils.
# The figures of the issue (one host vs three, time to "stack up", cycles to zero torque):
#   tests/multihost/multihost.sh build measure
set(multihost_script ${CMAKE_CURRENT_SOURCE_DIR}/multihost.sh)
function(pkm_multihost_test name)
  add_test(NAME ${name} COMMAND ${multihost_script} ${PROJECT_BINARY_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES
      LABELS "multihost;integration" RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
endfunction()
pkm_multihost_test(multihost_discovery multicast ds-none)
pkm_multihost_test(multihost_discovery_server ds ds-backup ds-kill)
pkm_multihost_test(multihost_faults link-down loss clock)
# DDS Security across hosts without multicast (unicast peers): the rogue tests from the
# operator's host; an operator's circle.
pkm_multihost_test(multihost_security secured)
