// A synthetic co-calibration scene for the calibrate unit tests: straight 3-D edges on the walls
// of a box room around the LiDAR, the camera edge image they make through a known calibration,
// and LiDAR edge points sampled along them.
#pragma once

#include <vector>

#include "stages/calibrate/core.h"

namespace hm::calibrate::test {

struct Synthetic {
  formats::Calibration truth;
  Image8 camera_edges;                  // 1-px edges rendered through the truth
  std::vector<Eigen::Vector3d> points;  // P in the lidar frame [m]
};

// rows: image rows (columns = 1.195 rows); `seed` places the segments; `noise_m` perturbs P.
Synthetic MakeSynthetic(int rows, unsigned seed, double noise_m);

}  // namespace hm::calibrate::test
