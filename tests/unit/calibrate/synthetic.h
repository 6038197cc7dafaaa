// A synthetic co-calibration scene for the calibrate unit tests: straight 3-D edges on the walls
// of a box room around the LiDAR, the camera edge image they make through a known calibration,
// and LiDAR edge points sampled along them.
#pragma once

#include <vector>

#include "stages/calibrate/core.h"

namespace hm::calibrate::test {

struct Synthetic {
  formats::Calibration truth;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;  // the 3-D edges [m]
  Image8 camera_edges;                  // 1-px edges rendered through the truth
  std::vector<Eigen::Vector3d> points;  // P in the lidar frame [m]
};

// rows: image rows (columns = 1.195 rows); `seed` places the segments; `noise_m` perturbs P.
Synthetic MakeSynthetic(int rows, unsigned seed, double noise_m);

// The 1-px edge image of the segments seen through the truth by the camera of a LiDAR whose
// frame is `lidar_from_ref` from the reference frame of the segments (another gimbal state).
Image8 RenderView(const Synthetic& s, const Eigen::Isometry3d& lidar_from_ref);

}  // namespace hm::calibrate::test
