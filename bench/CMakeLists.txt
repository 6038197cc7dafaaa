# Benchmarks, built with -DHYBRIDMAP_BUILD_BENCH=ON and run by hand (never in CI); their
# figures and commands are recorded in docs/BENCHMARKS.md.

# GICP core vs PCL's GeneralizedIterativeClosestPoint on the real pair and a synthetic pair.
add_executable(gicp_bench gicp_bench.cpp)
target_include_directories(gicp_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gicp_bench PRIVATE HM_SHARED_DATA_DIR="${HM_ROOT}/../shared/data")
target_link_libraries(gicp_bench PRIVATE hm_common ${PCL_LIBRARIES} hm_warnings)
# GCC 12 reports a false -Warray-bounds deep inside Eigen's umeyama, which PCL's GICP template
# instantiates in this file; the code is third-party, so only this target silences it.
target_compile_options(gicp_bench PRIVATE -Wno-array-bounds)
