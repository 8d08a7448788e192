# The stack split over three hosts (network namespaces on a bridge, link-local addresses).
# Real processes, real DDS, iptables. Needs root and network namespaces; skipped with the
# reason (exit 77) where the kernel refuses them. Select them with `ctest -L multihost`.
#
# Registered: the cases that pass today, multicast discovery and "no multicast, no server"
# (a clear failure from pkm status --wait-ready). Not registered until they pass (issue 11):
# ds (the stack through a Discovery Server: the stack does not come up yet), ds-backup,
# ds-kill, link-down, loss, clock. Run them by hand:
#   tests/multihost/multihost.sh build ds ds-backup ds-kill link-down loss clock
set(multihost_script ${CMAKE_CURRENT_SOURCE_DIR}/multihost.sh)
add_test(NAME multihost_discovery COMMAND ${multihost_script} ${PROJECT_BINARY_DIR} multicast ds-none)
set_tests_properties(multihost_discovery PROPERTIES
    LABELS "multihost;integration" RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
