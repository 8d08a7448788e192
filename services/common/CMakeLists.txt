# What every service shares: arguments, signals, start-up errors, logging outside the loop.
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# pkm::service_cores: the pure cycle cores of the supervisor, controller and estimator (and the
# trajectory plan they share), on plain types: no DDS, no threads, no logging (it links none
# of them, so that it cannot include them). Unit-tested in-process (tests/services).
add_library(pkm_service_cores STATIC trajectory_request.cpp supervisor_core.cpp
                                     controller_core.cpp estimator_core.cpp)
add_library(pkm::service_cores ALIAS pkm_service_cores)
target_include_directories(pkm_service_cores PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_service_cores PUBLIC pkm::control pkm::kinematics pkm::model
                                        PRIVATE pkm::singularity pkm_warnings)

add_library(pkm_service STATIC service_main.cpp event_log.cpp gateway_safety.cpp
                               trajectory_plan.cpp operator_gate.cpp)
add_library(pkm::service ALIAS pkm_service)
target_include_directories(pkm_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_service PUBLIC pkm::service_cores pkm::dds pkm::control pkm::control_config pkm::kinematics pkm::model spdlog::spdlog Threads::Threads
                                  PRIVATE pkm_warnings)
