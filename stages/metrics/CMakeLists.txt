add_library(hm_stage_metrics STATIC error_maps.cpp measures.cpp mesh_distance.cpp metrics_stage.cpp)
target_include_directories(hm_stage_metrics SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hm_stage_metrics PUBLIC hm_common hm_stage_fine
  PRIVATE hm_warnings OpenMP::OpenMP_CXX CGAL::CGAL ${PCL_LIBRARIES})
