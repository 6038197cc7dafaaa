add_library(hm_stage_coarse STATIC voxel_map.cpp ieskf.cpp odometry.cpp evaluation.cpp
            outputs.cpp inputs.cpp options.cpp coarse_stage.cpp)
target_link_libraries(hm_stage_coarse PUBLIC hm_common PRIVATE hm_warnings Threads::Threads)
