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
target_link_libraries(test_interop PRIVATE pkm::dds pkm::process GTest::gtest pkm_warnings)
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
target_link_libraries(test_dds_statistics PRIVATE pkm::dds pkm::process fastrtps fastcdr GTest::gtest
                                                  pkm_warnings)
target_compile_definitions(test_dds_statistics PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>")
# A statistics monitor as a process of its own (measurements: what a monitor attached costs).
add_executable(statistics_monitor statistics_monitor.cpp)
add_dependencies(statistics_monitor pkm_statistics_headers)
target_include_directories(statistics_monitor SYSTEM PRIVATE ${PKM_STATISTICS_OUT})
target_link_libraries(statistics_monitor PRIVATE fastrtps fastcdr pkm_warnings)
target_compile_definitions(statistics_monitor PRIVATE
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml")
# About 2 s for both modes (the stack starts twice). It failed once in CI with a reliable
# reader (statistics_monitor.hpp: why the monitor's readers are best effort).
gtest_discover_tests(test_dds_statistics PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)

# ROS 2 names (--ros2-names): the ROS 2 interface package idl/ros2/pkm as a ROS 2 user builds
# it, without ROS 2: Debian's `rosidl translate --to idl` (rosidl-tools) turns the .msg files
# into IDL, Cyclone's idlc compiles that IDL to C, and cyclone_ros2_probe reads the stack with
# it under the ROS 2 topic and type names.
find_program(ROSIDL_EXECUTABLE rosidl REQUIRED)
file(STRINGS ${ROSIDL_EXECUTABLE} PKM_ROSIDL_SHEBANG LIMIT_COUNT 1)
string(REGEX REPLACE "^#! *([^ ]+).*" "\\1" PKM_ROSIDL_PYTHON "${PKM_ROSIDL_SHEBANG}")
set(PKM_ROS2_PACKAGE ${PROJECT_SOURCE_DIR}/idl/ros2/pkm)
set(PKM_ROS2_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/ros2/idl)  # pkm/msg/X.idl
set(PKM_ROS2_C_OUT ${CMAKE_CURRENT_BINARY_DIR}/ros2/c)      # pkm/msg/X.c, X.h
set(PKM_ROS2_MESSAGES CycleStamp JointState EndEffectorState DriveCommand DriveStatus Trajectory
                      SupervisorState SingularityStatus OperatorCommand ControllerStatus)
set(msg_files)
set(msg_paths)
set(idl_files)
set(c_files)
foreach(m ${PKM_ROS2_MESSAGES})
  list(APPEND msg_files msg/${m}.msg)
  list(APPEND msg_paths ${PKM_ROS2_PACKAGE}/msg/${m}.msg)
  list(APPEND idl_files ${PKM_ROS2_IDL_OUT}/pkm/msg/${m}.idl)
  list(APPEND c_files ${PKM_ROS2_C_OUT}/pkm/msg/${m}.c)
endforeach()
add_custom_command(
  OUTPUT ${idl_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PKM_ROS2_IDL_OUT}/pkm
  COMMAND ${ROSIDL_EXECUTABLE} translate --to idl -o ${PKM_ROS2_IDL_OUT}/pkm pkm ${msg_files}
          > /dev/null
  WORKING_DIRECTORY ${PKM_ROS2_PACKAGE}
  DEPENDS ${msg_paths}
  COMMENT "rosidl translate --to idl: the ROS 2 interface package idl/ros2/pkm"
  VERBATIM)
foreach(m ${PKM_ROS2_MESSAGES})
  # idlc without type information (-t): the name is the ROS 2 one at run time, as
  # rmw_cyclonedds gives it. Its "@verbatim is currently not supported" (the .msg comments) is
  # left out of the build log.
  add_custom_command(
    OUTPUT ${PKM_ROS2_C_OUT}/pkm/msg/${m}.c ${PKM_ROS2_C_OUT}/pkm/msg/${m}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PKM_ROS2_C_OUT}/pkm/msg
    COMMAND sh -c "out=$(\"$0\" \"$@\" 2>&1); rc=$?; printf '%s\\n' \"$out\" | grep -v '@verbatim is currently not supported' >&2; exit $rc"
            ${CYCLONE_IDLC} -t -x final -I ${PKM_ROS2_IDL_OUT} -o ${PKM_ROS2_C_OUT}/pkm/msg
            ${PKM_ROS2_IDL_OUT}/pkm/msg/${m}.idl
    DEPENDS ${idl_files}
    COMMENT "idlc (Cyclone DDS): C types of the ROS 2 message pkm/msg/${m}"
    VERBATIM)
endforeach()
add_executable(cyclone_ros2_probe cyclone_ros2_probe.c ${c_files})
target_include_directories(cyclone_ros2_probe PRIVATE ${PKM_ROS2_C_OUT})
target_link_libraries(cyclone_ros2_probe PRIVATE CycloneDDS::ddsc m)
target_compile_options(cyclone_ros2_probe PRIVATE -Wall -Wextra $<$<BOOL:${PKM_WERROR}>:-Werror>)

add_executable(test_ros2_names test_ros2_names.cpp)
target_include_directories(test_ros2_names PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                   ${PROJECT_SOURCE_DIR}/tests/stack)
target_link_libraries(test_ros2_names PRIVATE pkm::dds pkm::process GTest::gtest nlohmann_json::nlohmann_json
                                              pkm_warnings)
target_compile_definitions(test_ros2_names PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml"
    PKM_IDL="${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl"
    PKM_ROS2_PACKAGE="${PKM_ROS2_PACKAGE}"
    PKM_ROSIDL_PYTHON="${PKM_ROSIDL_PYTHON}"
    PKM_CLI="$<TARGET_FILE:pkm>"
    PKM_SIM_GATEWAY="$<TARGET_FILE:pkm-sim-gateway>"
    PKM_ESTIMATOR="$<TARGET_FILE:pkm-estimator>"
    PKM_CONTROLLER="$<TARGET_FILE:pkm-controller>"
    PKM_SUPERVISOR="$<TARGET_FILE:pkm-supervisor>"
    PKM_CYCLONE_ROS2_PROBE="$<TARGET_FILE:cyclone_ros2_probe>")
add_dependencies(test_ros2_names pkm pkm-sim-gateway pkm-estimator pkm-controller pkm-supervisor
                 cyclone_ros2_probe)
gtest_discover_tests(test_ros2_names PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
