# import: ROS bags -> raw session folder (not a chain stage; the chain's input).
add_library(hm_stage_import STATIC gimbal_states.cpp lidar_points.cpp options.cpp
            session_writer.cpp import_run.cpp import_command.cpp)
target_link_libraries(hm_stage_import PUBLIC hm_common hm_formats_ros1 PRIVATE hm_warnings)
