add_executable(test_mcap test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE pkm::mcap GTest::gtest_main pkm_warnings)
pkm_unit_test(test_mcap)
