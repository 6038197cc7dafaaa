add_executable(import_unit_test import_unit_test.cpp bag_records_test.cpp)
target_link_libraries(import_unit_test PRIVATE hm_stage_import GTest::gtest_main hm_warnings)
target_compile_definitions(import_unit_test PRIVATE HM_SOURCE_DIR="${HM_ROOT}")
gtest_discover_tests(import_unit_test DISCOVERY_TIMEOUT 60)
# The CDR decoders against eProsima Fast CDR (ROS 2's serializer; Debian libfastcdr-dev, a test
# package).
find_package(fastcdr QUIET)
if(fastcdr_FOUND)
  add_executable(cdr_fastcdr_test cdr_fastcdr_test.cpp)
  target_link_libraries(cdr_fastcdr_test PRIVATE hm_formats fastcdr GTest::gtest_main hm_warnings)
  gtest_discover_tests(cdr_fastcdr_test DISCOVERY_TIMEOUT 60)
else()
  message(WARNING "libfastcdr-dev not found: cdr_fastcdr_test (CDR decoders vs Fast CDR) not built")
endif()
