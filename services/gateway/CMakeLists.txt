# The gateway written once: loop, clock, command guard, watchdog, operator gate, latency and
# status publishing over a GatewayBackend (the plant in sim-gateway, the drives in drive-gateway).
add_library(pkm_gateway STATIC gateway_config.cpp gateway_node.cpp)
add_library(pkm::gateway ALIAS pkm_gateway)
target_include_directories(pkm_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_gateway PUBLIC pkm::service PRIVATE pkm_warnings)
