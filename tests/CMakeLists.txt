# Unit tests per library, integration tests of the command line and services.
add_subdirectory(model)
add_subdirectory(kinematics)
add_subdirectory(singularity)
add_subdirectory(dynamics)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(cli)
add_subdirectory(dds)
add_subdirectory(mcap)
add_subdirectory(process)
add_subdirectory(canopen)
add_subdirectory(fuzz)
add_subdirectory(services)
add_subdirectory(stack_cli)
add_subdirectory(stack)
add_subdirectory(security)
add_subdirectory(interop)
add_subdirectory(guest)
add_subdirectory(multihost)

# The main job's build target (deploy/scripts/run-main.sh): pkm and the services, no test or
# benchmark (read from ninja's own graph).
if(CMAKE_GENERATOR MATCHES "Ninja")
  add_test(NAME main_job_target
           COMMAND ${PROJECT_SOURCE_DIR}/tests/build_targets/main_job_target.sh
                   ${CMAKE_MAKE_PROGRAM} ${CMAKE_BINARY_DIR})
  set_tests_properties(main_job_target PROPERTIES LABELS cli)
endif()

