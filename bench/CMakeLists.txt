# Benchmarks: run by hand (off in CI); figures and commands go to docs/BENCHMARKS.md.
add_executable(ingest_bench ingest_bench.cpp)
target_include_directories(ingest_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(ingest_bench PRIVATE hm_formats ${PCL_LIBRARIES} hm_warnings)
add_executable(las_bench las_bench.cpp)
target_link_libraries(las_bench PRIVATE hm_formats hm_warnings)
# plan on a truth-built coarse map (tests/stage/plan_fixture.cpp).
add_executable(plan_bench plan_bench.cpp ${HM_ROOT}/tests/stage/plan_fixture.cpp)
target_link_libraries(plan_bench PRIVATE hm_stage_plan hm_warnings)
