add_executable(import_unit_test import_unit_test.cpp bag_records_test.cpp)
target_link_libraries(import_unit_test PRIVATE hm_stage_import GTest::gtest_main hm_warnings)
target_compile_definitions(import_unit_test PRIVATE HM_SOURCE_DIR="${HM_ROOT}")
gtest_discover_tests(import_unit_test DISCOVERY_TIMEOUT 60)
