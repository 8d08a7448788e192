# The CAN layer on a real Linux CAN stack: a QEMU guest with Debian's kernel (run-in-guest.sh)
# runs the SocketCAN tests and the scenarios of can-scenarios.sh on vcan0. Each test exits 77
# (a skip, with the reason) only where the guest cannot start.
set(guest ${CMAKE_CURRENT_SOURCE_DIR})
set(guest_out ${CMAKE_CURRENT_BINARY_DIR})
if(TARGET test_canopen_transport)
  add_test(NAME guest.runner COMMAND ${guest}/runner-test.sh ${guest_out}/runner)
  set_tests_properties(guest.runner PROPERTIES LABELS guest SKIP_RETURN_CODE 77
                       RESOURCE_LOCK pkm_guest TIMEOUT 400)
  add_test(NAME guest.socketcan_transport
           COMMAND ${guest}/gtest-in-guest.sh $<TARGET_FILE:test_canopen_transport> "SocketCan.*" 3
                   ${guest_out}/socketcan)
  set_tests_properties(guest.socketcan_transport PROPERTIES LABELS guest SKIP_RETURN_CODE 77
                       RESOURCE_LOCK pkm_guest TIMEOUT 400)
endif()
