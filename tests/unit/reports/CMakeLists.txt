add_executable(reports_unit_test batch_test.cpp viewer_test.cpp verdict_test.cpp)
target_link_libraries(reports_unit_test PRIVATE hm_reports hm_test_support GTest::gtest_main
                      hm_warnings)
gtest_discover_tests(reports_unit_test DISCOVERY_TIMEOUT 60)
