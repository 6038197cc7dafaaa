// Trajectory accuracy against truth: ATE after an SE(3) Umeyama alignment (no scale) and the
// relative pose error over a fixed travelled distance (Sturm et al., IROS 2012; KITTI-style
// per-distance RPE). Estimates are matched to truth interpolated at their stamps.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "formats/tum.h"

namespace hm::coarse {

struct TrajectoryErrors {
  int matched = 0;                  // estimate poses inside the truth's time span
  double ate_rmse_m = 0;            // after alignment [m]
  double ate_max_m = 0;             // [m]
  double ate_unaligned_rmse_m = 0;  // in the map frame as estimated [m]
  int rpe_pairs = 0;
  double rpe_trans_pct = 0;      // mean translation error per distance [%]
  double rpe_trans_max_pct = 0;  // [%]
  double rpe_rot_deg = 0;        // mean rotation error per distance [deg]
  double path_length_m = 0;      // along the truth [m]
  Eigen::Isometry3d truth_from_estimate = Eigen::Isometry3d::Identity();
};

// Pose of a sorted trajectory at stamp (linear / slerp; clamped at the ends).
Eigen::Isometry3d InterpolateTrajectory(const std::vector<formats::StampedPose>& traj,
                                        double stamp);

// Throws std::invalid_argument when fewer than three poses overlap in time.
TrajectoryErrors EvaluateTrajectory(const std::vector<formats::StampedPose>& estimate,
                                    const std::vector<formats::StampedPose>& truth,
                                    double rpe_distance_m);

}  // namespace hm::coarse
