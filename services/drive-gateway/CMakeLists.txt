# pkm-drive-gateway: the CiA 402 drives on CAN behind the gateway's topics.
# The CAN side of its loop, without DDS (also the CAN-only driver's, tests/guest).
add_library(pkm_can_cycle_io STATIC can_cycle_io.cpp)
target_include_directories(pkm_can_cycle_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_can_cycle_io PUBLIC pkm::canopen PRIVATE pkm_warnings)
# The gateway (services/gateway) over the drives.
add_library(pkm_drive_backend STATIC drive_backend.cpp)
target_include_directories(pkm_drive_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_drive_backend PUBLIC pkm::gateway pkm::canopen pkm::canopen_config
                                        PRIVATE pkm_can_cycle_io pkm_warnings)
add_executable(pkm-drive-gateway main.cpp)
target_link_libraries(pkm-drive-gateway PRIVATE pkm_drive_backend pkm_warnings)
