add_library(hm_stage_plan STATIC occupancy.cpp surface.cpp visibility.cpp selection.cpp
            ordering.cpp planner.cpp options.cpp plan_svg.cpp plan_io.cpp plan_stage.cpp)
target_link_libraries(hm_stage_plan PUBLIC hm_common PRIVATE hm_warnings OpenMP::OpenMP_CXX)
