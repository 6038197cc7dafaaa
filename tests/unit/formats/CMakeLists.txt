add_executable(formats_test csv_test.cpp pcd_test.cpp ply_test.cpp misc_test.cpp session_test.cpp
  las_test.cpp laz_test.cpp laz_coder_test.cpp draco_test.cpp ptx_test.cpp e57_test.cpp e57_layout_test.cpp)
target_sources(formats_test PRIVATE stations_test.cpp)
target_link_libraries(formats_test PRIVATE hm_formats hm_test_support GTest::gtest_main hm_warnings)
target_compile_definitions(formats_test PRIVATE HM_TEST_DATA_DIR="${HM_ROOT}/tests/data")
gtest_discover_tests(formats_test DISCOVERY_TIMEOUT 60)
