# pipeline/: the top — the binary and its command table. Imports stages/, sim/, reports/.
add_library(hm_pipeline STATIC commands.cpp convert.cpp slurm_options.cpp)
target_link_libraries(hm_pipeline PUBLIC hm_stage_ingest hm_stage_calibrate hm_stage_coarse
                      hm_stage_plan hm_stage_fine hm_stage_register hm_stage_metrics
                      hm_stage_export hm_stage_intrinsics hm_reports hm_common PRIVATE hm_warnings)
target_link_libraries(hm_pipeline PUBLIC hm_stage_import)
target_link_libraries(hm_pipeline PUBLIC hm_sim)

add_executable(hybridmap main.cpp)
target_link_libraries(hybridmap PRIVATE hm_pipeline hm_warnings)
# The binary lands at build/hybridmap, where the Makefile and the docs expect it.
set_target_properties(hybridmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
