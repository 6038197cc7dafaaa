// Calibration YAML, shared by simulate's truth, calibrate's output and every later stage:
//   camera_from_lidar: {matrix: [16, row-major]}
//   intrinsics: {u0, v0, c, d, e, a: [a0, ..., an]}
//   image: {rows, cols, ring_min_px, ring_max_px}
// u is the row and v the column coordinate (docs/calibration-format.md).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hm::formats {

struct RingIntrinsics {
  double u0 = 0, v0 = 0;       // image centre [px] (row, column)
  double c = 1, d = 0, e = 0;  // affine [[c, d], [e, 1]] (unitless)
  std::vector<double> a;       // r(θ) = a0 + a1 θ + ... [px, px/rad, px/rad², ...]
};

struct ImageGeometry {
  int rows = 0, cols = 0;  // image size [px]
  double ring_min_px = 0;  // inner radius of the valid ring about (u0, v0) [px]
  double ring_max_px = 0;  // outer radius [px]
};

struct Calibration {
  Eigen::Isometry3d camera_from_lidar = Eigen::Isometry3d::Identity();
  RingIntrinsics intrinsics;
  ImageGeometry image;
};

// Parses the three sections from a node (file is used in messages). Throws FormatError.
Calibration CalibrationFromYaml(const YAML::Node& n, const std::string& file);
Calibration ReadCalibration(const std::string& path);
YAML::Node CalibrationToYaml(const Calibration& cal);
// Writes the schema plus any extra top-level keys in `extra` (e.g. calibrate's rounds).
void WriteCalibration(const std::string& path, const Calibration& cal,
                      const YAML::Node& extra = YAML::Node());

RingIntrinsics IntrinsicsFromYaml(const YAML::Node& n, const std::string& file,
                                  const std::string& key);
ImageGeometry ImageGeometryFromYaml(const YAML::Node& n, const std::string& file,
                                    const std::string& key);

}  // namespace hm::formats
