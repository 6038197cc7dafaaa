# Unit tests of the simulator's physics (issue 3). Hooked from tests/CMakeLists.txt with
# add_subdirectory(unit/sim).
add_executable(test_sim
  camera_test.cpp imu_test.cpp lidar_test.cpp ray_caster_test.cpp session_test.cpp
  georeference_test.cpp config_test.cpp)
target_link_libraries(test_sim PRIVATE hm_sim hm_formats GTest::gtest_main hm_warnings)
include(GoogleTest)
# The session tests run the simulator several times: give discovery and runs time.
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
