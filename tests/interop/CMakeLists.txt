# Other DDS implementations and generic DDS tools against the running stack (issue 13).
# Eclipse Cyclone DDS (Debian cyclonedds-dev, idlc from cyclonedds-tools) is the foreign vendor:
# its C types are compiled here from the shipped idl/pkm_msgs.idl, as a user of the stack would.
enable_language(C)
find_package(CycloneDDS REQUIRED)
find_program(CYCLONE_IDLC idlc REQUIRED)
set(PKM_CYCLONE_OUT ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
add_custom_command(
  OUTPUT ${PKM_CYCLONE_OUT}/pkm_msgs.c ${PKM_CYCLONE_OUT}/pkm_msgs.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PKM_CYCLONE_OUT}
  COMMAND ${CYCLONE_IDLC} -x final -o ${PKM_CYCLONE_OUT} ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl
  COMMENT "idlc (Cyclone DDS): C types of idl/pkm_msgs.idl"
  VERBATIM)
add_executable(cyclone_probe cyclone_probe.c ${PKM_CYCLONE_OUT}/pkm_msgs.c)
target_include_directories(cyclone_probe PRIVATE ${PKM_CYCLONE_OUT})
target_link_libraries(cyclone_probe PRIVATE CycloneDDS::ddsc)
target_compile_options(cyclone_probe PRIVATE -Wall -Wextra $<$<BOOL:${PKM_WERROR}>:-Werror>)

# A Fast DDS tool with no compiled pkm types (links Fast DDS only, not pkm::msgs).
add_executable(fastdds_typeless_probe fastdds_typeless_probe.cpp)
target_link_libraries(fastdds_typeless_probe PRIVATE fastrtps fastcdr pkm_warnings)

add_executable(test_interop test_interop.cpp)
target_include_directories(test_interop PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                ${PROJECT_SOURCE_DIR}/tests/stack)
target_link_libraries(test_interop PRIVATE pkm::dds GTest::gtest pkm_warnings)
target_compile_definitions(test_interop PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>"
    PKM_CYCLONE_PROBE="$<TARGET_FILE:cyclone_probe>"
    PKM_TYPELESS_PROBE="$<TARGET_FILE:fastdds_typeless_probe>")
add_dependencies(test_interop pkm-sim-gateway pkm-estimator pkm-controller pkm-supervisor
                 cyclone_probe fastdds_typeless_probe)
# One stack at a time (two cores; each test starts four processes).
gtest_discover_tests(test_interop PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Fast DDS statistics as a monitoring tool reads them: the statistics types come from the
# types.idl that libfastrtps-dev ships; the library itself has their code, so only the headers
# are generated here (the generated .cxx is not compiled, nothing is defined twice).
find_file(FASTDDS_STATISTICS_IDL fastdds/statistics/types.idl REQUIRED)
set(PKM_STATISTICS_OUT ${CMAKE_CURRENT_BINARY_DIR}/statistics)
add_custom_command(
  OUTPUT ${PKM_STATISTICS_OUT}/types.h ${PKM_STATISTICS_OUT}/typesPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PKM_STATISTICS_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${PKM_STATISTICS_OUT} ${FASTDDS_STATISTICS_IDL} > /dev/null
  DEPENDS ${FASTDDS_STATISTICS_IDL}
  COMMENT "fastddsgen: headers of Fast DDS's statistics types"
  VERBATIM)
add_custom_target(pkm_statistics_headers DEPENDS ${PKM_STATISTICS_OUT}/typesPubSubTypes.h)
add_executable(test_dds_statistics test_dds_statistics.cpp)
add_dependencies(test_dds_statistics pkm_statistics_headers pkm-sim-gateway pkm-estimator
                 pkm-controller pkm-supervisor)
target_include_directories(test_dds_statistics SYSTEM PRIVATE ${PKM_STATISTICS_OUT})
target_include_directories(test_dds_statistics PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                       ${PROJECT_SOURCE_DIR}/tests/stack)
target_link_libraries(test_dds_statistics PRIVATE pkm::dds fastrtps fastcdr GTest::gtest
                                                  pkm_warnings)
target_compile_definitions(test_dds_statistics PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>")
gtest_discover_tests(test_dds_statistics PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
