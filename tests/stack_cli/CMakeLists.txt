# Tests of the stack's command line (topics, echo, operator commands, trajectories, status,
# launch) over real DDS with real processes, and of the deployment files.

# Stand-in service executables for `pkm launch` (symlinked as pkm-sim-gateway etc.).
# The test processes take the CLI's Fast DDS 2.9 workaround (pkm::stack_client) and sanitizer
# defaults too.
set(PKM_FASTDDS_WORKAROUND ${PROJECT_SOURCE_DIR}/services/pkm/dds_sanitizer_defaults.cpp)
add_executable(pkm_fake_service fake_service.cpp ${PKM_FASTDDS_WORKAROUND})
target_link_libraries(pkm_fake_service PRIVATE pkm::stack_client pkm::dds fastrtps pkm_warnings)

set(PKM_STACK_CLI_DEFS
    PKM_EXE="$<TARGET_FILE:pkm>"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_FAKE_SERVICE="$<TARGET_FILE:pkm_fake_service>"
    PKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET pkm_plot)
  list(APPEND PKM_STACK_CLI_DEFS PKM_HAVE_PLOT=1)
endif()

foreach(name test_stack_cli test_stack_launch test_deploy)
  add_executable(${name} ${name}.cpp ${PKM_FASTDDS_WORKAROUND})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  # pkm::stack_client: gatewayReflects() is tested directly (test_stack_cli).
  target_link_libraries(${name} PRIVATE pkm::stack_client pkm::process pkm::dds fastrtps
                        nlohmann_json::nlohmann_json yaml-cpp GTest::gtest_main pkm_warnings)
  target_compile_definitions(${name} PRIVATE ${PKM_STACK_CLI_DEFS})
  add_dependencies(${name} pkm pkm_fake_service)
  gtest_discover_tests(${name} PROPERTIES LABELS cli)
endforeach()

# test_deploy installs this build (cmake --install into a temporary root): everything the
# install rules name must be built first.
target_compile_definitions(test_deploy PRIVATE PKM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_deploy pkm-sim-gateway pkm-drive-gateway pkm-drive-emulator pkm-estimator
                 pkm-controller pkm-supervisor)

# The compose demo for real: the runtime image from this build, docker-compose up with the demo
# service, and the bad-input cases (deploy/scripts/test-compose.sh). Skipped (exit 77, with its
# reason) only where no Docker engine can be started. Alone: it builds an image and runs the
# whole stack.
add_test(NAME deploy_compose_demo
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/scripts/test-compose.sh ${PROJECT_BINARY_DIR})
set_tests_properties(deploy_compose_demo PROPERTIES LABELS deploy SKIP_RETURN_CODE 77
                                                    RUN_SERIAL TRUE TIMEOUT 1500)
