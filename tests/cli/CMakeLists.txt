# Tests of the `pkm` command line: they run the built executable.
add_executable(test_cli_kinematics test_cli_kinematics.cpp)
target_include_directories(test_cli_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_cli_kinematics PRIVATE pkm::kinematics pkm::model
                      nlohmann_json::nlohmann_json GTest::gtest_main pkm_warnings)
target_compile_definitions(test_cli_kinematics PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_EXE="$<TARGET_FILE:pkm>")
add_dependencies(test_cli_kinematics pkm)
gtest_discover_tests(test_cli_kinematics PROPERTIES LABELS cli)

# --help and usage errors of every service and bench (they run the built executables).
add_executable(test_usage test_usage.cpp)
target_include_directories(test_usage PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_usage PRIVATE GTest::gtest_main pkm_warnings)
set(pkm_usage_binaries pkm-sim-gateway pkm-drive-gateway pkm-drive-emulator pkm-estimator
                       pkm-controller pkm-supervisor)
target_compile_definitions(test_usage PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_EXE="$<TARGET_FILE:pkm>"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_DRIVE_GATEWAY="$<TARGET_FILE:pkm-drive-gateway>"
    PKM_DRIVE_EMULATOR="$<TARGET_FILE:pkm-drive-emulator>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>")
if(PKM_BUILD_BENCH)  # bench/ is added after tests/: its targets are known at generate time
  target_compile_definitions(test_usage PRIVATE
      PKM_BENCH_KINEMATICS="$<TARGET_FILE:bench_kinematics>"
      PKM_BENCH_DYNAMICS="$<TARGET_FILE:bench_dynamics>"
      PKM_BENCH_CONTROL="$<TARGET_FILE:bench_control>"
      PKM_BENCH_STACK="$<TARGET_FILE:bench_stack>")
  list(APPEND pkm_usage_binaries bench_kinematics bench_dynamics bench_control bench_stack)
  if(TARGET pkm_drive_emulator_node)
    target_compile_definitions(test_usage PRIVATE
                               PKM_BENCH_CANOPEN="$<TARGET_FILE:bench_canopen>")
    list(APPEND pkm_usage_binaries bench_canopen)
  endif()
endif()
add_dependencies(test_usage pkm ${pkm_usage_binaries})
gtest_discover_tests(test_usage PROPERTIES LABELS cli)

# pkm::cmdline, the one parser (generated help, one-line errors), in-process.
add_executable(test_cmdline test_cmdline.cpp)
target_link_libraries(test_cmdline PRIVATE pkm::cmdline GTest::gtest_main pkm_warnings)
pkm_unit_test(test_cmdline)

# pkm's subcommand options (cli_args: a view of the parsed CLI::App), in-process.
add_executable(test_cli_args test_cli_args.cpp)
target_link_libraries(test_cli_args PRIVATE pkm_cli_common GTest::gtest_main pkm_warnings)
pkm_unit_test(test_cli_args)
