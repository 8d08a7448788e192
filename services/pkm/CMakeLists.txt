# The `pkm` command line: one executable, one file per subcommand.
add_library(pkm_cli_common STATIC cli_args.cpp cli_common.cpp)
target_include_directories(pkm_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_cli_common PUBLIC pkm::cmdline pkm::singularity pkm::kinematics pkm::model nlohmann_json::nlohmann_json
                                     PRIVATE CLI11::CLI11 pkm_warnings)

add_executable(pkm main.cpp cmd_ik.cpp cmd_fk.cpp cmd_atlas.cpp cmd_dynamics.cpp cmd_simulate.cpp
                   cmd_track.cpp)
target_link_libraries(pkm PRIVATE pkm_cli_common pkm::atlas_report pkm::plot pkm::sim pkm::dynamics pkm_warnings)
target_link_libraries(pkm PRIVATE pkm::closed_loop pkm::control_config)

# The stack's commands (topics, echo, status, operator, trajectories, launch) over pkm::dds.
# The client side (operator / trajectory protocol, topic monitor, readiness, topic table and
# JSON) is pkm::stack_client (services/stack_client); the process supervisor is pkm::process.
target_sources(pkm PRIVATE cmd_topics.cpp cmd_status.cpp cmd_operator.cpp cmd_trajectory.cpp
                           cmd_launch.cpp dds_cli_options.cpp dds_tracking_recorder.cpp
                           launch_binaries.cpp launch_demo.cpp dds_sanitizer_defaults.cpp)
target_link_libraries(pkm PRIVATE pkm::dds pkm::stack_client pkm::process)

# pkm record / replay / plot: MCAP files with the IDL text as each type's omgidl schema,
# embedded from idl/pkm_msgs.idl into a header generated in the build tree.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl)
file(READ ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl PKM_IDL_TEXT)
configure_file(pkm_idl_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/pkm_idl_text.hpp @ONLY)
# With ROS 2 names, the ros2msg schemas (what rosbag2 and Foxglove decode ROS 2 messages by):
# the .msg files of the interface package idl/ros2/pkm, embedded the same way.
file(GLOB PKM_ROS2_MSG_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/ros2/pkm/msg/*.msg)
set(PKM_ROS2_MSG_ENTRIES "")
foreach(f ${PKM_ROS2_MSG_FILES})
  get_filename_component(m ${f} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
  file(READ ${f} text)
  string(APPEND PKM_ROS2_MSG_ENTRIES "    {\"${m}\", R\"pkm_msg(${text})pkm_msg\"},\n")
endforeach()
configure_file(pkm_ros2_msg_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/pkm_ros2_msg_text.hpp
               @ONLY)
target_include_directories(pkm PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_sources(pkm PRIVATE cmd_record.cpp cmd_replay.cpp cmd_plot.cpp mcap_recording.cpp)
target_link_libraries(pkm PRIVATE pkm::mcap)
target_link_libraries(pkm PRIVATE pkm::service)  # gateway_safety: a rejection in words
target_compile_definitions(pkm PRIVATE
    PKM_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_DEFAULT_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml")
if(TARGET pkm_plot)
  target_compile_definitions(pkm PRIVATE PKM_HAVE_PLOT=1)
  target_link_libraries(pkm PRIVATE pkm::plot)
endif()
