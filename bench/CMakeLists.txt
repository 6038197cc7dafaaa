# Benchmarks: run by hand (off in CI), figures in docs/BENCHMARKS.md.
add_executable(coarse_bench coarse_bench.cpp ${HM_ROOT}/tests/unit/coarse/synthetic.cpp)
target_link_libraries(coarse_bench PRIVATE hm_stage_coarse hm_warnings)
