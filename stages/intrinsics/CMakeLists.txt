# intrinsics: target-based calibration of the ring camera from checkerboard images (the
# paper's OCamCalib baseline). A tool command, not a stage of the chain.
add_library(hm_stage_intrinsics STATIC
  options.cpp corners.cpp linear_init.cpp refine.cpp command_io.cpp intrinsics_command.cpp)
target_link_libraries(hm_stage_intrinsics
  PUBLIC hm_common
  PRIVATE hm_warnings Ceres::ceres ${OpenCV_LIBS})
target_include_directories(hm_stage_intrinsics SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
