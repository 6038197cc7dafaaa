add_executable(metrics_unit_test error_maps_test.cpp measures_test.cpp selection_test.cpp)
target_link_libraries(metrics_unit_test PRIVATE hm_stage_metrics hm_test_support
                      GTest::gtest_main hm_warnings)
gtest_discover_tests(metrics_unit_test DISCOVERY_TIMEOUT 60)
