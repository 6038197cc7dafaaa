# Benchmarks: run by hand (off in CI); figures and commands go to docs/BENCHMARKS.md.
add_executable(ingest_bench ingest_bench.cpp)
target_include_directories(ingest_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(ingest_bench PRIVATE hm_formats ${PCL_LIBRARIES} hm_warnings)
add_executable(las_bench las_bench.cpp)
target_link_libraries(las_bench PRIVATE hm_formats hm_warnings)
add_executable(calibrate_bench calibrate_bench.cpp)
target_link_libraries(calibrate_bench PRIVATE hm_stage_calibrate hm_warnings)
