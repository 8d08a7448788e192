# DDS Security over the real services, the pkm command line and real DDS, with a PKI made by
# deploy/security/make-pki.sh in a temporary directory (openssl).
add_executable(test_security test_security.cpp
               ${PROJECT_SOURCE_DIR}/services/pkm/dds_sanitizer_defaults.cpp)
target_include_directories(test_security PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                 ${PROJECT_SOURCE_DIR}/tests/stack_cli)
target_link_libraries(test_security PRIVATE pkm::stack_client pkm::process pkm::dds fastrtps nlohmann_json::nlohmann_json
                                            GTest::gtest pkm_warnings)
target_compile_definitions(test_security PRIVATE
    PKM_EXE="$<TARGET_FILE:pkm>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_security pkm pkm-sim-gateway pkm-estimator pkm-controller pkm-supervisor)
# Every test registered, run serially (timing: two secured stacks and the unsecured demo
# on two cores). The secured start-up flake that kept SecuredStack.* out (about 1 start-up in 5:
# a pair of participants never authenticated) was Fast DDS 2.9.1's unlocked shared temporaries
# in SecurityManager with multicast discovery; the secured participant profile discovers over
# unicast only (deploy/dds/pkm-profiles.xml, pkm_participant_secured).
gtest_discover_tests(test_security PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 400)

# A participant without credentials that tries to command the stack (multihost case `secured`).
add_executable(pkm-rogue-writer rogue_writer.cpp)
target_link_libraries(pkm-rogue-writer PRIVATE pkm::dds pkm_warnings)
