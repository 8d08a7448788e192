add_executable(test_mcap test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE pkm::mcap pkm::process GTest::gtest_main pkm_warnings)
pkm_unit_test(test_mcap)

# pkm record / replay / plot over a real lock-step demo stack, judged by @mcap/core and
# @foxglove/omgidl-serialization (pinned in node/package-lock.json; npm ci into the build tree).
add_test(NAME mcap_record_replay
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_record_replay.sh $<TARGET_FILE:pkm>
                 ${PROJECT_BINARY_DIR})
set_tests_properties(mcap_record_replay PROPERTIES LABELS cli TIMEOUT 600)
