# The rendered checkerboards, a library of their own: intrinsics_bench links it too.
add_library(hm_test_board_render STATIC board_render.cpp)
target_link_libraries(hm_test_board_render PUBLIC hm_stage_intrinsics PRIVATE hm_warnings)
add_executable(intrinsics_test intrinsics_test.cpp)
target_link_libraries(intrinsics_test PRIVATE hm_test_board_render hm_stage_intrinsics hm_test_support GTest::gtest_main
                      hm_warnings)
gtest_discover_tests(intrinsics_test DISCOVERY_TIMEOUT 60)
