add_executable(common_test options_test.cpp camera_model_test.cpp geometry_test.cpp)
target_link_libraries(common_test PRIVATE hm_common hm_test_support GTest::gtest_main hm_warnings)
gtest_discover_tests(common_test DISCOVERY_TIMEOUT 60)

# GICP core: synthetic station scans and the real pair in tests/data (copied into the repo).
add_executable(gicp_test gicp_test.cpp)
target_compile_definitions(gicp_test PRIVATE HM_TEST_DATA_DIR="${HM_ROOT}/tests/data")
target_link_libraries(gicp_test PRIVATE hm_common GTest::gtest_main hm_warnings)
gtest_discover_tests(gicp_test DISCOVERY_TIMEOUT 60)

# PNG writer and the SVG cell raster, decoded by OpenCV (an independent reader).
add_executable(cell_raster_test cell_raster_test.cpp)
target_include_directories(cell_raster_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cell_raster_test PRIVATE hm_common opencv_core opencv_imgcodecs
                      GTest::gtest_main hm_warnings)
gtest_discover_tests(cell_raster_test DISCOVERY_TIMEOUT 60)

add_executable(kdtree_test kdtree_test.cpp)
target_link_libraries(kdtree_test PRIVATE hm_common GTest::gtest_main hm_warnings)
gtest_discover_tests(kdtree_test DISCOVERY_TIMEOUT 60)
