add_executable(test_service_common test_service_common.cpp)
target_include_directories(test_service_common PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_service_common PRIVATE pkm::service GTest::gtest_main pkm_warnings)
pkm_unit_test(test_service_common)

# The gateway node over a recording backend, in one process with real DDS (lock-step).
add_executable(test_gateway_node test_gateway_node.cpp)
target_include_directories(test_gateway_node PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_gateway_node PRIVATE pkm::gateway pkm::model GTest::gtest_main
                                                pkm_warnings)
target_compile_definitions(test_gateway_node PRIVATE
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
# A unit test (label unit: also under ASan), with Fast DDS's intra-process delivery off.
gtest_discover_tests(test_gateway_node PROPERTIES LABELS unit ENVIRONMENT
    "FASTRTPS_DEFAULT_PROFILES_FILE=${CMAKE_CURRENT_SOURCE_DIR}/no-intraprocess.xml")
add_dependencies(pkm_unit_tests test_gateway_node)

# The pure cycle cores of the supervisor, controller and estimator, in-process (no DDS).
add_executable(test_service_cores test_supervisor_core.cpp test_controller_core.cpp
                                  test_estimator_core.cpp test_four_chain_cores.cpp)
target_include_directories(test_service_cores PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_service_cores PRIVATE pkm::service_cores pkm::control_config
                                                 pkm::singularity GTest::gtest_main pkm_warnings)
target_compile_definitions(test_service_cores PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml")
pkm_unit_test(test_service_cores)

# Their cycles do not allocate (the allocation guard of tests/control).
add_executable(test_service_cores_allocation test_service_cores_allocation.cpp)
target_include_directories(test_service_cores_allocation PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_service_cores_allocation PRIVATE pkm_allocation_guard
                                                            pkm::service_cores pkm::control_config
                                                            pkm::dds
                                                            GTest::gtest_main pkm_warnings)
target_compile_definitions(test_service_cores_allocation PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_service_cores_allocation)
