add_executable(test_service_common test_service_common.cpp)
target_link_libraries(test_service_common PRIVATE pkm::service GTest::gtest_main pkm_warnings)
pkm_unit_test(test_service_common)

# The gateway node over a recording backend, in one process with real DDS (lock-step).
add_executable(test_gateway_node test_gateway_node.cpp)
target_link_libraries(test_gateway_node PRIVATE pkm::gateway pkm::model GTest::gtest_main
                                                pkm_warnings)
target_compile_definitions(test_gateway_node PRIVATE
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
# A unit test (label unit: also under ASan), with Fast DDS's intra-process delivery off.
gtest_discover_tests(test_gateway_node PROPERTIES LABELS unit ENVIRONMENT
    "FASTRTPS_DEFAULT_PROFILES_FILE=${CMAKE_CURRENT_SOURCE_DIR}/no-intraprocess.xml")
add_dependencies(pkm_unit_tests test_gateway_node)
