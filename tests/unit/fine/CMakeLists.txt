# fine: RunFine on a ray-cast room with encoder and prior errors (synthetic, a few seconds).
add_executable(fine_test fine_test.cpp)
target_link_libraries(fine_test PRIVATE hm_stage_fine GTest::gtest_main hm_warnings)
gtest_discover_tests(fine_test DISCOVERY_TIMEOUT 60)
