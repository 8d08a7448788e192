# Integration tests: the real service processes over real DDS on this machine, in lock-step.
add_executable(test_stack test_stack_tracking.cpp test_stack_faults.cpp
                          test_stack_first_trajectory.cpp test_stack_placement.cpp)
target_include_directories(test_stack PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                              ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_stack PRIVATE pkm::dds pkm::process pkm::kinematics pkm::model nlohmann_json::nlohmann_json GTest::gtest_main
                                         pkm_warnings)
target_compile_definitions(test_stack PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>"
    PKM_EXE="$<TARGET_FILE:pkm>"
    PKM_MAKE_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh")
add_dependencies(test_stack pkm-sim-gateway pkm-estimator pkm-controller pkm-supervisor pkm)
# One stack at a time: the machine has two cores and each test starts four processes.
gtest_discover_tests(test_stack PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
