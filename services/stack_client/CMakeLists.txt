# pkm::stack_client: the client side of the running stack, for the `pkm` command line, the
# tests and the benches. The operator / trajectory protocol (dds_commander: sequence numbers,
# re-sends, the supervisor's and the gateway's confirmation, fresh trajectory ids and the
# verdict), the topic monitor (dds_topic_monitor.hpp), "is the stack up?"
# (dds_stack_readiness), the topic table and the samples as JSON (dds_message_json), and the
# Fast DDS 2.9 type workaround. The CLI only parses and prints around it.
add_library(pkm_stack_client STATIC dds_commander.cpp dds_stack_readiness.cpp dds_topic_table.cpp
                                    dds_message_json.cpp dds_fastdds_workaround.cpp)
add_library(pkm::stack_client ALIAS pkm_stack_client)
target_include_directories(pkm_stack_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Namespace pkm::stack_client. findTopic throws a cmdline::UsageError (a topic name is user input).
target_link_libraries(pkm_stack_client PUBLIC pkm::dds pkm::cmdline nlohmann_json::nlohmann_json
                                       PRIVATE pkm_warnings)
