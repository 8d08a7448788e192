# The stack split over three hosts (network namespaces on a bridge, link-local addresses):
# discovery (multicast, Discovery Server, its backup, without it, killed) and network faults
# (link down, 5 % UDP loss, a clock 2 s ahead). Real processes, real DDS, iptables. Needs root
# and network namespaces; skipped with the reason (exit 77) where the kernel refuses them.
# Select them with `ctest -L multihost`.
set(multihost_script ${CMAKE_CURRENT_SOURCE_DIR}/multihost.sh)
add_test(NAME multihost_discovery
         COMMAND ${multihost_script} ${PROJECT_BINARY_DIR} multicast ds ds-none ds-backup ds-kill)
add_test(NAME multihost_faults
         COMMAND ${multihost_script} ${PROJECT_BINARY_DIR} link-down loss clock)
set_tests_properties(multihost_discovery multihost_faults PROPERTIES
    LABELS "multihost;integration" RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
