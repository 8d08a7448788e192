add_executable(test_process test_process.cpp)
target_include_directories(test_process PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_process PRIVATE pkm::process GTest::gtest_main pkm_warnings)
pkm_unit_test(test_process)

add_executable(test_cpus test_cpus.cpp)
target_include_directories(test_cpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_cpus PRIVATE pkm::process GTest::gtest_main pkm_warnings)
pkm_unit_test(test_cpus)
