# calibrate: targetless camera intrinsics + camera–LiDAR extrinsics (edges + KDE + Ceres).
add_library(hm_stage_calibrate STATIC
  options.cpp image_edges.cpp stitch.cpp lidar_edges.cpp kde.cpp projection_error.cpp
  solver.cpp outputs.cpp calibrate_stage.cpp)
target_include_directories(hm_stage_calibrate SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hm_stage_calibrate
  PUBLIC hm_common
  PRIVATE hm_warnings Ceres::ceres ${OpenCV_LIBS} ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
# PCL's GICP instantiates Eigen's SSE loads on 3-float vectors, which GCC 12 flags with
# -Warray-bounds inside the system headers (a known false positive); only for this file.
set_source_files_properties(stitch.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
