// coarse: LiDAR-inertial odometry over the mobile run (FAST-LIO2-style iterated error-state
// Kalman filter with point-to-plane residuals against an incremental voxel-hash map), giving
// W/coarse/trajectory.tum (map_from_base, one pose per frame at the frame's last point time),
// the coarse map PLY, per-frame diagnostics and a top-view SVG. Miao et al. (RA-L 2023) build
// their coarse map with FAST-LIO2 in the same way.
#pragma once

#include <string>

#include "stages/common/stage.h"

namespace hm::coarse {

struct CoarseOptions : StageOptions {
  std::string mode;                 // lio | lidar_only | external [-]
  std::string external_trajectory;  // TUM file of map_from_base for mode external [-]
  int num_threads;                  // threads of undistortion and correspondence search [-]
  // Static initialization (gravity direction and gyro bias from the first IMU samples).
  double init_duration_s;          // length of the static window at the IMU start [s]
  int init_min_samples;            // fewer IMU samples in the window is an error [-]
  double init_max_gyro_std_radps;  // larger gyro spread means "not static" [rad/s]
  double init_max_acc_std_mps2;    // larger accelerometer spread means "not static" [m/s^2]
  double imu_max_gap_s;            // a longer gap between IMU samples is an error [s]
  // IMU noise model (per sample, FAST-LIO2 style discrete process noise).
  double gyro_noise_radps;      // white noise σ of one gyro sample [rad/s]
  double acc_noise_mps2;        // white noise σ of one accelerometer sample [m/s^2]
  double gyro_bias_walk;        // gyro bias random walk [rad/s/√s]
  double acc_bias_walk;         // accelerometer bias random walk [m/s^2/√s]
  double init_gyro_bias_sigma;  // prior σ of the gyro bias after init [rad/s]
  double init_acc_bias_sigma;   // prior σ of the accelerometer bias [m/s^2]
  double init_gravity_sigma;    // prior σ of each gravity component [m/s^2]
  // Scan preprocessing.
  double min_range_m;   // points closer to the sensor are dropped (robot body) [m]
  double max_range_m;   // points farther are dropped [m]
  double scan_voxel_m;  // voxel size of the per-frame downsampling for the update [m]
  // Incremental voxel-hash map used for the residuals.
  double map_voxel_m;            // voxel edge of the hash map [m]
  int map_max_points_per_voxel;  // points kept per voxel at most [-]
  double map_min_spacing_m;      // a new point closer than this to a kept one is skipped [m]
  double map_max_distance_m;     // voxels farther from the sensor are dropped (memory) [m]
  // Point-to-plane measurement model.
  int knn;                           // neighbours for the plane fit [-]
  double max_neighbor_dist_m;        // farthest allowed neighbour [m]
  double plane_max_residual_m;       // a neighbour farther from the fitted plane rejects it [m]
  double plane_max_flatness;         // largest ratio smallest / middle variance of a plane [-]
  double lidar_sigma_m;              // σ of one point-to-plane residual [m]
  double outlier_residual_m;         // residuals beyond this (after the first pass) are dropped [m]
  int max_iterations;                // iterations of the iterated update [-]
  int research_iterations;           // iterations that always search neighbours again [-]
  double converge_rot_rad;           // stop when the rotation increment is below this [rad]
  double converge_trans_m;           // ... and the translation increment is below this [m]
  int min_matched_points;            // fewer matched points: the frame is not updated [-]
  double degenerate_min_eigenvalue;  // LiDAR information below this is dropped [-]
  // LiDAR-only baseline (constant-velocity prediction, KISS-ICP style).
  double cv_sigma_rot_rad;  // prior σ of the constant-velocity rotation prediction [rad]
  double cv_sigma_pos_m;    // prior σ of the constant-velocity position prediction [m]
  // Outputs and evaluation.
  double output_voxel_m;  // voxel size of the written coarse map [m]
  double svg_cell_m;      // cell size of the top-view picture [m]
  double rpe_distance_m;  // path length of the relative pose error [m]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

// The stage definition for the command table.
const StageDef& CoarseStage();

}  // namespace hm::coarse
