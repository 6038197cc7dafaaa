# fine: RunFine on a ray-cast room with encoder and prior errors (synthetic, a few seconds).
add_executable(fine_test fine_test.cpp)
target_link_libraries(fine_test PRIVATE hm_stage_fine GTest::gtest_main hm_warnings)
gtest_discover_tests(fine_test DISCOVERY_TIMEOUT 60)
if(TARGET hm_sim)
  # Denoise on the simulator's room, a block's edges and a 5 cm slab (tens of seconds).
  add_executable(denoise_test denoise_test.cpp)
  target_link_libraries(denoise_test PRIVATE hm_stage_fine hm_stage_metrics hm_sim
                        GTest::gtest_main hm_warnings)
  gtest_discover_tests(denoise_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
