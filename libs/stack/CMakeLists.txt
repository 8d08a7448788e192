# pkm::service_cores: the stack's logic on plain types (stack_samples.hpp): the pure cycle
# cores of the supervisor, controller and estimator, the trajectory plan they share, and the
# gateway's operator gate. No DDS, no threads, no logging (it links none of them, so that it
# cannot include them); libs/dds/convert.hpp turns the IDL samples into these types.
# Unit-tested in-process (tests/services).
add_library(pkm_service_cores STATIC trajectory_request.cpp supervisor_core.cpp
                                     controller_core.cpp estimator_core.cpp operator_gate.cpp)
add_library(pkm::service_cores ALIAS pkm_service_cores)
target_include_directories(pkm_service_cores PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_service_cores PUBLIC pkm::control pkm::kinematics pkm::model
                                        PRIVATE pkm::singularity pkm_warnings)
