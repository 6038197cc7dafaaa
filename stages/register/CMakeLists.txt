add_library(hm_stage_register STATIC
  alignment.cpp fine_align.cpp initial.cpp levelled_align.cpp options.cpp pcl_align.cpp tls_input.cpp
  register_stage.cpp)
target_include_directories(hm_stage_register SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hm_stage_register PUBLIC hm_common
  PRIVATE hm_warnings OpenMP::OpenMP_CXX ${PCL_LIBRARIES})
# GCC 12 reports -Warray-bounds inside PCL/Eigen SSE code (a known false positive on
# Eigen::Vector3f loads in system headers); silenced for this file only.
set_source_files_properties(pcl_align.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
