add_executable(register_unit_test alignment_test.cpp initial_test.cpp levelled_test.cpp
  tls_laz_test.cpp)
target_link_libraries(register_unit_test PRIVATE hm_stage_register GTest::gtest_main hm_warnings
  OpenMP::OpenMP_CXX)
gtest_discover_tests(register_unit_test DISCOVERY_TIMEOUT 60)
