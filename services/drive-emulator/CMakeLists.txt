# pkm-drive-emulator: one CiA 402 drive per actuated joint on a CAN port, driving the plant simulator.
add_library(pkm_drive_emulator_node STATIC drive_emulator.cpp emulator_control.cpp control_socket.cpp)
target_include_directories(pkm_drive_emulator_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_drive_emulator_node PUBLIC pkm::canopen pkm::canopen_config pkm::sim pkm::model
                                              PRIVATE pkm_warnings)
add_executable(pkm-drive-emulator main.cpp)
target_link_libraries(pkm-drive-emulator PRIVATE pkm_drive_emulator_node pkm::gateway
                                                 pkm_warnings)
