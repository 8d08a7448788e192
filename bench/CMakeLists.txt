add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE pkm::singularity pkm::kinematics pkm::model
                                               benchmark::benchmark pkm_warnings)
target_compile_definitions(bench_kinematics PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")

add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE pkm::sim pkm::dynamics pkm::kinematics pkm::model
                                             benchmark::benchmark pkm_warnings)
target_compile_definitions(bench_dynamics PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")

add_executable(bench_control bench_control.cpp)
target_include_directories(bench_control PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(bench_control PRIVATE pkm::control pkm::kinematics pkm::model
                                            benchmark::benchmark pkm_warnings)
target_compile_definitions(bench_control PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")

# Whole-stack latency and throughput (starts the real service processes).
add_executable(bench_stack bench_stack.cpp)
target_include_directories(bench_stack PRIVATE ${PROJECT_SOURCE_DIR}/tests/stack
                                               ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(bench_stack PRIVATE pkm::cmdline pkm::dds pkm::process pkm::stack_client pkm_warnings)
target_compile_definitions(bench_stack PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>")
add_dependencies(bench_stack pkm-sim-gateway pkm-estimator pkm-controller pkm-supervisor)

# CANopen: gateway processing per cycle, the cycle's frames and bits as measured on the bus.
if(TARGET pkm_drive_emulator_node)
  add_executable(bench_canopen bench_canopen.cpp)
  target_link_libraries(bench_canopen PRIVATE pkm_drive_emulator_node pkm::canopen pkm::canopen_config
                                              benchmark::benchmark pkm_warnings)
  target_compile_definitions(bench_canopen PRIVATE
                             PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml")
endif()

# Cost against the number of chains N = 2..8 (control step, estimator, plant period).
add_executable(bench_scaling bench_scaling.cpp)
target_include_directories(bench_scaling PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(bench_scaling PRIVATE pkm::control pkm::sim pkm::dynamics pkm::kinematics pkm::model
                                            benchmark::benchmark pkm_warnings)
