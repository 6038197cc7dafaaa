add_executable(coarse_test synthetic.cpp odometry_test.cpp voxel_map_test.cpp outputs_test.cpp)
target_link_libraries(coarse_test PRIVATE hm_stage_coarse hm_test_support GTest::gtest_main
                      hm_warnings)
gtest_discover_tests(coarse_test DISCOVERY_TIMEOUT 60)
