add_executable(intrinsics_test intrinsics_test.cpp board_render.cpp)
target_link_libraries(intrinsics_test PRIVATE hm_stage_intrinsics hm_test_support GTest::gtest_main
                      hm_warnings)
gtest_discover_tests(intrinsics_test DISCOVERY_TIMEOUT 60)
