# pkm-sim-gateway: the gateway (services/gateway) over the plant simulator (libs/sim).
add_library(pkm_plant_backend STATIC plant_backend.cpp)
target_include_directories(pkm_plant_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_plant_backend PUBLIC pkm::gateway pkm::sim PRIVATE pkm_warnings)
add_executable(pkm-sim-gateway main.cpp)
target_link_libraries(pkm-sim-gateway PRIVATE pkm_plant_backend pkm_warnings)
