add_executable(test_sim test_plant.cpp)
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_sim PRIVATE pkm::sim pkm::dynamics pkm::kinematics pkm::model
                                       GTest::gtest_main pkm_warnings)
target_compile_definitions(test_sim PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_sim)

# pkm simulate from the command line (runs the built executable).
add_executable(test_cli_simulate test_cli_simulate.cpp)
target_include_directories(test_cli_simulate PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_cli_simulate PRIVATE pkm::sim pkm::model GTest::gtest_main pkm_warnings)
target_compile_definitions(test_cli_simulate PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
                           PKM_EXE="$<TARGET_FILE:pkm>")
add_dependencies(test_cli_simulate pkm)
gtest_discover_tests(test_cli_simulate PROPERTIES LABELS cli)

# The MuJoCo plant against the project's plant (two formulations, the same paths).
add_executable(test_mujoco_plant test_mujoco_plant.cpp)
target_include_directories(test_mujoco_plant PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_mujoco_plant PRIVATE pkm::sim pkm::kinematics pkm::model
                                                GTest::gtest_main pkm_warnings)
target_compile_definitions(test_mujoco_plant PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml")
pkm_unit_test(test_mujoco_plant)
