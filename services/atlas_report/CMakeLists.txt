# pkm::atlas_report: the singularity atlas report `pkm atlas` writes (atlas.json, the CSVs and
# the PNG plots of every actuation), for the command line, the tests and the benches.
add_library(pkm_atlas_report STATIC atlas_report.cpp)
add_library(pkm::atlas_report ALIAS pkm_atlas_report)
target_include_directories(pkm_atlas_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_atlas_report PUBLIC pkm::singularity pkm::kinematics
                                              nlohmann_json::nlohmann_json
                                       PRIVATE pkm_cli_common  # the JSON forms of the CLI
                                               pkm::plot pkm_warnings)
