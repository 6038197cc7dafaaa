add_library(hm_stage_fine STATIC fine.cpp graph.cpp maps.cpp options.cpp outputs.cpp denoise.cpp
            fine_stage.cpp)
target_link_libraries(hm_stage_fine PUBLIC hm_common PRIVATE hm_warnings Ceres::ceres
                      OpenMP::OpenMP_CXX)
