add_executable(test_singularity test_singular_set.cpp test_classification.cpp test_rank.cpp)
target_include_directories(test_singularity PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_singularity PRIVATE pkm::singularity pkm::kinematics pkm::model
                                               GTest::gtest_main pkm_warnings)
target_compile_definitions(test_singularity PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_singularity)

add_executable(test_plot test_plot.cpp)
target_link_libraries(test_plot PRIVATE pkm::plot PkgConfig::CAIRO GTest::gtest_main pkm_warnings)
pkm_unit_test(test_plot)

# Runs the built `pkm` binary.
add_executable(test_cli_atlas test_cli_atlas.cpp)
target_link_libraries(test_cli_atlas PRIVATE pkm::kinematics pkm::model nlohmann_json::nlohmann_json
                                             PkgConfig::CAIRO GTest::gtest_main pkm_warnings)
target_compile_definitions(test_cli_atlas PRIVATE PKM_BINARY="$<TARGET_FILE:pkm>"
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml")
add_dependencies(test_cli_atlas pkm)
gtest_discover_tests(test_cli_atlas PROPERTIES LABELS cli)

# The atlas report as a library (services/atlas_report), without the command line.
add_executable(test_atlas_report test_atlas_report.cpp)
target_include_directories(test_atlas_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_atlas_report PRIVATE pkm::atlas_report pkm::model GTest::gtest_main
                                                pkm_warnings)
target_compile_definitions(test_atlas_report PRIVATE
                           PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml")
pkm_unit_test(test_atlas_report)
