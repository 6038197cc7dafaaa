# The synthetic mobile run, a library of its own: coarse_bench links it too.
add_library(hm_test_coarse_synthetic STATIC synthetic.cpp)
target_link_libraries(hm_test_coarse_synthetic PUBLIC hm_stage_coarse PRIVATE hm_warnings)
add_executable(coarse_test odometry_test.cpp voxel_map_test.cpp outputs_test.cpp)
target_link_libraries(coarse_test PRIVATE hm_test_coarse_synthetic hm_stage_coarse hm_test_support GTest::gtest_main
                      hm_warnings)
gtest_discover_tests(coarse_test DISCOVERY_TIMEOUT 60)
