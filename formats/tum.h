// TUM RGB-D trajectory text: one pose per line, "stamp x y z qx qy qz qw", '#' comments.
// In hybridmap every TUM file holds map_from_base(stamp) (FRAMES.md).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hm::formats {

struct StampedPose {
  double stamp = 0.0;                                      // session clock [s]
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // target_from_source at stamp
};

// Throws FormatError (file:line) for a short line, a bad number, a non-unit quaternion
// (|q| off by > 1e-3) or stamps that do not strictly increase.
std::vector<StampedPose> ReadTum(const std::string& path);
std::vector<StampedPose> ParseTum(const std::string& text, const std::string& path);
void WriteTum(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace hm::formats
