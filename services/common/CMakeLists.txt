# What every service shares: arguments, signals, start-up errors, logging outside the loop.
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

add_library(pkm_service STATIC service_main.cpp event_log.cpp gateway_safety.cpp)
add_library(pkm::service ALIAS pkm_service)
target_include_directories(pkm_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_service PUBLIC pkm::cmdline pkm::process pkm::service_cores pkm::dds pkm::dds_convert pkm::control pkm::control_config pkm::kinematics pkm::model spdlog::spdlog Threads::Threads
                                  PRIVATE pkm_warnings)
