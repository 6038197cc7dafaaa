add_executable(export_test colorize_test.cpp colorize_blocks_test.cpp georef_test.cpp images_test.cpp surfaces_test.cpp
  point_order_test.cpp scans_e57_test.cpp)
target_link_libraries(export_test PRIVATE hm_stage_export hm_test_scene GTest::gtest_main
  ${GeographicLib_LIBRARIES} PkgConfig::PROJ hm_warnings)
target_include_directories(export_test SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
gtest_discover_tests(export_test DISCOVERY_TIMEOUT 60)
