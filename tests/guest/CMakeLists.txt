# The CAN layer on a real Linux CAN stack: a QEMU guest with Debian's kernel (run-in-guest.sh)
# runs the SocketCAN tests and the scenarios of can-scenarios.sh on vcan0. Each test exits 77
# (a skip, with the reason) only where the guest cannot start; check_cycles runs on the host.
# pkm-can-cycle: the drive gateway's CAN side (CanCycleIo, DriveNetwork) without DDS.
if(TARGET pkm_can_cycle_io)
add_executable(pkm-can-cycle can_cycle.cpp)
target_link_libraries(pkm-can-cycle PRIVATE pkm_can_cycle_io pkm::canopen pkm::canopen_config pkm::model
                                            pkm_warnings)
endif()

set(guest ${CMAKE_CURRENT_SOURCE_DIR})
set(guest_out ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME guest.check_cycles COMMAND ${guest}/check-cycles-test.sh ${guest}/check-cycles.awk)
set_tests_properties(guest.check_cycles PROPERTIES LABELS script)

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
if(TARGET pkm-can-cycle AND TARGET pkm-drive-emulator)
  foreach(scenario cycle foreign linkdown)
    add_test(NAME guest.can_${scenario}
             COMMAND ${guest}/run-in-guest.sh --timeout 400 --out ${guest_out}/can_${scenario}
                     ${guest}/can-scenarios.sh ${scenario} --gateway $<TARGET_FILE:pkm-can-cycle>
                     --emulator $<TARGET_FILE:pkm-drive-emulator>
                     --config ${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml
                     --out ${guest_out}/can_${scenario})
    set_tests_properties(guest.can_${scenario} PROPERTIES LABELS guest SKIP_RETURN_CODE 77
                         RESOURCE_LOCK pkm_guest TIMEOUT 500)
  endforeach()
endif()
