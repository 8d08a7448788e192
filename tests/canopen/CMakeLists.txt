# CANopen: codecs (golden frames), SDO, CiA 402, the drive node, bus load, configuration.
add_executable(test_canopen test_codec_golden.cpp test_sdo.cpp test_cia402.cpp test_drive_node.cpp
                            test_bus_load.cpp test_can_config.cpp)
target_link_libraries(test_canopen PRIVATE pkm::canopen pkm::canopen_config pkm::model GTest::gtest_main
                                           pkm_warnings)
target_compile_definitions(test_canopen PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml")
pkm_unit_test(test_canopen)

# The gateway's master against the drive emulator on an in-memory bus: start-up and faults.
# (The emulator is a service; the tree may be configured before services/ registers it.)
if(TARGET pkm_drive_emulator_node)
add_executable(test_canopen_network test_drive_network.cpp)
target_include_directories(test_canopen_network PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
target_link_libraries(test_canopen_network PRIVATE pkm_drive_emulator_node pkm::canopen pkm::canopen_config
                                                   GTest::gtest_main pkm_warnings)
target_compile_definitions(test_canopen_network PRIVATE
    PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml")
pkm_unit_test(test_canopen_network)
endif()

# The transports: the unix stand-in (always) and SocketCAN on vcan0 (skipped where absent).
if(TARGET pkm_drive_emulator_node)
add_executable(test_canopen_transport test_transport.cpp)
target_link_libraries(test_canopen_transport PRIVATE pkm_drive_emulator_node pkm::canopen pkm::canopen_config
                                                     GTest::gtest_main pkm_warnings)
target_compile_definitions(test_canopen_transport PRIVATE
    PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml")
pkm_unit_test(test_canopen_transport)
endif()

# The drive gateway and the emulator as processes (unix stand-in, real DDS, lock-step); the
# stack harness starts the other services with the drive gateway in the sim gateway's place.
if(TARGET pkm-drive-gateway AND TARGET pkm-drive-emulator AND TARGET pkm-supervisor)
add_executable(test_drive_processes test_drive_processes.cpp)
target_include_directories(test_drive_processes PRIVATE ${PROJECT_SOURCE_DIR}/tests/stack
                                                        ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_drive_processes PRIVATE pkm_drive_emulator_node pkm::dds pkm::process nlohmann_json::nlohmann_json
                                                   GTest::gtest_main pkm_warnings)
target_compile_definitions(test_drive_processes PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-drive-gateway>"
    PKM_DRIVE_EMULATOR="$<TARGET_FILE:pkm-drive-emulator>"
    PKM_REAL_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml"
    PKM_FOUR_CHAIN_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain-can.yaml"
    PKM_EXE="$<TARGET_FILE:pkm>")
add_dependencies(test_drive_processes pkm-drive-gateway pkm-drive-emulator pkm-sim-gateway pkm-estimator
                                      pkm-controller pkm-supervisor pkm)
gtest_discover_tests(test_drive_processes PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
endif()
