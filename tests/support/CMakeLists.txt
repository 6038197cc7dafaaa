add_library(hm_test_support STATIC test_support.cpp png_writer.cpp map_fixture.cpp)
target_link_libraries(hm_test_support PUBLIC hm_formats GTest::gtest PRIVATE hm_warnings)
target_compile_definitions(hm_test_support PUBLIC
  HM_BINARY="$<TARGET_FILE:hybridmap>" HM_SOURCE_DIR="${HM_ROOT}")
# The analytic ring-camera scene of the export tests (needs the camera model of hm_common).
add_library(hm_test_scene STATIC ring_scene.cpp)
target_link_libraries(hm_test_scene PUBLIC hm_common PRIVATE hm_warnings)
