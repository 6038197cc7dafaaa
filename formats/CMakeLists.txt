# formats/: one reader/writer per file format. The ground of the project: imports nothing of
# ours, only third-party libraries.
add_library(hm_formats STATIC
  atomic_file.cpp calibration.cpp csv.cpp image_header.cpp manifest.cpp pcd.cpp ply.cpp
  png.cpp point_cloud.cpp session.cpp session_index.cpp sha256.cpp tum.cpp yaml_util.cpp
  las.cpp las_reader.cpp draco_io.cpp ptx.cpp)
target_include_directories(hm_formats PUBLIC ${HM_ROOT})
target_link_libraries(hm_formats
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE hm_warnings OpenMP::OpenMP_CXX draco::draco ZLIB::ZLIB)
# LZF, the codec of PCD binary_compressed bodies (declared in pcd.h).
target_sources(hm_formats PRIVATE lzf.cpp)
