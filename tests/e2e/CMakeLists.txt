add_executable(cli_test cli_test.cpp make_chain_test.cpp nightly_test.cpp report_browser_test.cpp
               simulate_ingest_test.cpp)
target_link_libraries(cli_test PRIVATE hm_formats hm_test_support GTest::gtest_main hm_warnings)
add_dependencies(cli_test hybridmap)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60)
