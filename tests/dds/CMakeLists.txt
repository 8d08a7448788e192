add_executable(test_dds test_dds_layer.cpp)
target_include_directories(test_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(test_dds PRIVATE pkm::dds GTest::gtest_main pkm_warnings)
target_compile_definitions(test_dds PRIVATE
    PKM_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml")
pkm_unit_test(test_dds)

# libs/dds/convert: the IDL samples to the stack's plain types and back, field by field, and
# the cycle's conversions without allocation (no DDS traffic).
add_executable(test_dds_convert test_convert.cpp)
target_link_libraries(test_dds_convert PRIVATE pkm_allocation_guard pkm::dds_convert
                                               GTest::gtest_main pkm_warnings)
pkm_unit_test(test_dds_convert)
