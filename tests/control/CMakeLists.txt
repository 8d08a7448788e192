add_executable(test_control test_trajectory.cpp test_tracking_observer.cpp
                            test_torque_distribution.cpp test_null_space_qp.cpp
                            test_controller_config_loader.cpp
                            test_computed_torque.cpp test_kinematic_controller.cpp)
target_include_directories(test_control PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_control PRIVATE pkm::control pkm::control_config pkm::dynamics
                                           pkm::kinematics pkm::model GTest::gtest_main
                                           pkm_warnings)
target_compile_definitions(test_control PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_control)

# The allocation guard (allocation_guard.hpp): a binary that links it replaces operator new /
# delete and wraps the C allocator, so every no-allocation test is its own binary.
add_library(pkm_allocation_guard OBJECT allocation_guard.cpp)
target_include_directories(pkm_allocation_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_allocation_guard PRIVATE pkm_warnings)
target_link_options(pkm_allocation_guard INTERFACE
                    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc
                    -Wl,--wrap=posix_memalign)

# The no-allocation test of one control step.
add_executable(test_control_allocation test_control_step_allocation.cpp)
target_include_directories(test_control_allocation PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_control_allocation PRIVATE pkm_allocation_guard pkm::control
                                                      pkm::kinematics pkm::model
                                                      GTest::gtest_main pkm_warnings)
target_compile_definitions(test_control_allocation PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_control_allocation)

# Closed loop against the simulated plant (the Fig. 11 reproduction at library level).
add_executable(test_control_closed_loop test_closed_loop.cpp)
target_include_directories(test_control_closed_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_control_closed_loop PRIVATE pkm::closed_loop pkm::control_config
                                                       pkm::control pkm::dynamics pkm::kinematics
                                                       pkm::model GTest::gtest_main pkm_warnings)
target_compile_definitions(test_control_closed_loop PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_control_closed_loop)

# pkm track from the command line (runs the built executable).
if(TARGET pkm)
  add_executable(test_cmd_track test_cmd_track.cpp)
  target_include_directories(test_cmd_track PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_link_libraries(test_cmd_track PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                                               pkm_warnings)
  target_compile_definitions(test_cmd_track PRIVATE
      PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
      PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml"
      PKM_EXE="$<TARGET_FILE:pkm>")
  add_dependencies(test_cmd_track pkm)
  gtest_discover_tests(test_cmd_track PROPERTIES LABELS cli)
endif()
