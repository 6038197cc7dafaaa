add_executable(cli_test cli_test.cpp make_chain_test.cpp nightly_test.cpp report_browser_test.cpp
               simulate_ingest_test.cpp)
target_link_libraries(cli_test PRIVATE hm_formats hm_test_support GTest::gtest_main hm_warnings)
add_dependencies(cli_test hybridmap)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60)

# export on a simulated session; needs the simulator's scene for the truth albedo.
if(TARGET hm_sim)
  add_executable(simulate_export_test simulate_export_test.cpp)
  target_link_libraries(simulate_export_test PRIVATE hm_sim hm_test_scene hm_test_support
                        GTest::gtest_main hm_warnings)
  add_dependencies(simulate_export_test hybridmap)
  gtest_discover_tests(simulate_export_test DISCOVERY_TIMEOUT 60)
endif()
