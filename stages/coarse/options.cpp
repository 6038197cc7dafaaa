// coarse's options: every key with its unit and range (defaults in configs/defaults.yaml), bound
// straight into the CoarseOptions the odometry (odometry.h) runs with.
#include "stages/coarse/coarse.h"

namespace hm::coarse {

void CoarseOptions::Bind(OptionBinder& b) {
  b.String("mode", &mode,
           "lio: LiDAR-inertial IESKF; lidar_only: same code without IMU (constant velocity); "
           "external: map with external_trajectory",
           {"lio", "lidar_only", "external"});
  b.String("external_trajectory", &external_trajectory,
           "TUM file of map_from_base for mode external (relative to the working directory)");
  b.Int("num_threads", &num_threads, "",
        "Threads of the undistortion and correspondence search (results do not depend on it)", 1,
        64);
  b.Double("init_duration_s", &init_duration_s, "s", "Static window at the IMU start", 0.05, 30);
  b.Int("init_min_samples", &init_min_samples, "", "Fewest IMU samples in the static window", 5,
        100000);
  b.Double("init_max_gyro_std_radps", &init_max_gyro_std_radps, "rad/s",
           "Largest gyro spread in the static window", 0, 1);
  b.Double("init_max_acc_std_mps2", &init_max_acc_std_mps2, "m/s^2",
           "Largest accelerometer spread in the static window", 0, 5);
  b.Double("imu_max_gap_s", &imu_max_gap_s, "s",
           "Longest gap between two IMU samples that propagation bridges", 1e-3, 10);
  b.Double("gyro_noise_radps", &gyro_noise_radps, "rad/s", "Gyro white noise per sample", 1e-6, 1);
  b.Double("acc_noise_mps2", &acc_noise_mps2, "m/s^2", "Accelerometer white noise per sample", 1e-6,
           10);
  b.Double("gyro_bias_walk", &gyro_bias_walk, "rad/s/sqrt(s)", "Gyro bias random walk", 0, 1);
  b.Double("acc_bias_walk", &acc_bias_walk, "m/s^2/sqrt(s)", "Accelerometer bias random walk", 0,
           1);
  b.Double("init_gyro_bias_sigma", &init_gyro_bias_sigma, "rad/s", "Prior sigma of the gyro bias",
           1e-6, 1);
  b.Double("init_acc_bias_sigma", &init_acc_bias_sigma, "m/s^2",
           "Prior sigma of the accelerometer bias", 1e-6, 5);
  b.Double("init_gravity_sigma", &init_gravity_sigma, "m/s^2", "Prior sigma of gravity", 1e-6, 5);
  b.Double("min_range_m", &min_range_m, "m", "Nearer points are dropped", 0, 100);
  b.Double("max_range_m", &max_range_m, "m", "Farther points are dropped", 0.1, 1000);
  b.Double("scan_voxel_m", &scan_voxel_m, "m", "Downsampling of a frame for the update", 0.01, 10);
  b.Double("map_voxel_m", &map_voxel_m, "m", "Voxel edge of the odometry map", 0.05, 10);
  b.Int("map_max_points_per_voxel", &map_max_points_per_voxel, "", "Points per map voxel", 1, 1000);
  b.Double("map_min_spacing_m", &map_min_spacing_m, "m", "Least spacing of map points", 0, 10);
  b.Double("map_max_distance_m", &map_max_distance_m, "m",
           "Map voxels farther from the sensor are dropped", 1, 10000);
  b.Int("knn", &knn, "", "Neighbours of the plane fit", 3, 50);
  b.Double("max_neighbor_dist_m", &max_neighbor_dist_m, "m", "Farthest plane neighbour", 0.01, 10);
  b.Double("plane_max_residual_m", &plane_max_residual_m, "m",
           "Largest neighbour distance from its fitted plane", 0.001, 1);
  b.Double("plane_max_flatness", &plane_max_flatness, "",
           "Largest ratio of the smallest to the middle variance of plane neighbours", 1e-6, 1);
  b.Double("lidar_sigma_m", &lidar_sigma_m, "m", "Sigma of a point-to-plane residual", 1e-4, 1);
  b.Double("outlier_residual_m", &outlier_residual_m, "m", "Larger residuals are ignored", 0.001,
           10);
  b.Int("max_iterations", &max_iterations, "", "Iterations of the iterated update", 1, 100);
  b.Int("research_iterations", &research_iterations, "",
        "First iterations that search neighbours again (later ones only while the step is "
        "large)",
        1, 100);
  b.Double("converge_rot_rad", &converge_rot_rad, "rad", "Rotation step that ends iterating", 0, 1);
  b.Double("converge_trans_m", &converge_trans_m, "m", "Translation step that ends iterating", 0,
           1);
  b.Int("min_matched_points", &min_matched_points, "",
        "Fewer matched points: the frame keeps its prediction", 6, 1000000);
  b.Double("degenerate_min_eigenvalue", &degenerate_min_eigenvalue, "",
           "Eigenvalues of the unweighted point-to-plane information below this are degenerate "
           "directions, left to the prediction",
           0, 1e9);
  b.Double("cv_sigma_rot_rad", &cv_sigma_rot_rad, "rad",
           "lidar_only: prior sigma of the predicted rotation", 1e-6, 10);
  b.Double("cv_sigma_pos_m", &cv_sigma_pos_m, "m",
           "lidar_only: prior sigma of the predicted "
           "position",
           1e-6, 100);
  b.Double("output_voxel_m", &output_voxel_m, "m", "Voxel size of the written coarse map", 0.005,
           10);
  b.Double("svg_cell_m", &svg_cell_m, "m", "Cell size of the top-view picture", 0.01, 10);
  b.Double("rpe_distance_m", &rpe_distance_m, "m", "Distance of the relative pose error", 0.1,
           1000);
}

bool CoarseOptions::Check(std::string* why) const {
  if (mode == "external" && external_trajectory.empty()) {
    *why = "mode external needs external_trajectory (a TUM file)";
    return false;
  }
  if (max_range_m <= min_range_m) {
    *why = "max_range_m must exceed min_range_m";
    return false;
  }
  if (map_max_points_per_voxel < knn) {
    *why = "map_max_points_per_voxel must be at least knn";
    return false;
  }
  return true;
}

}  // namespace hm::coarse
