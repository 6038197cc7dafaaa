// A synthetic mobile run for the coarse tests: an analytic scene of axis-aligned boxes (a
// 24 × 12 × 3.5 m room with pillars and crates), a smooth figure-eight base trajectory after
// a static hold, Mid-360-like frames (0.1 s, non-repetitive pattern, per-point time, range
// noise, motion distortion) and 200 Hz IMU samples from the trajectory's derivatives.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "formats/session.h"
#include "formats/tum.h"
#include "stages/coarse/odometry.h"

namespace hm::test {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct SyntheticScene {
  Box room;                 // we are inside it
  std::vector<Box> solids;  // we are outside them
  // Distance along the unit ray to the first surface (inf when none).
  double Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  // Distance from p to the nearest surface [m].
  double SurfaceDistance(const Eigen::Vector3d& p) const;
};

struct SyntheticRunOptions {
  double duration_s = 20;       // whole run incl. the hold [s]
  double hold_s = 2;            // static time at the start [s]
  double speed_scale = 1.0;     // scales the figure-eight rate [-]
  int points_per_frame = 3000;  // [-]
  double range_sigma_m = 0.01;  // [m]
  double gyro_sigma = 0.02;     // per sample [rad/s]
  double acc_sigma = 0.15;      // per sample [m/s²]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d(0.003, -0.002, 0.001);  // [rad/s]
  Eigen::Vector3d acc_bias = Eigen::Vector3d(0.02, -0.03, 0.02);      // [m/s²]
  bool distort = true;  // false: every point of a frame is measured at the frame end
  // A 44 m × 2 m corridor without features along it, driven at a varying speed (the
  // geometry leaves the position along the corridor unobserved beyond the LiDAR's reach).
  bool corridor = false;
  uint64_t seed = 7;
};

struct SyntheticRun {
  SyntheticScene scene;
  Eigen::Isometry3d base_from_lidar, lidar_from_imu;
  std::vector<coarse::LidarFrame> frames;
  std::vector<formats::ImuSample> imu;      // m/s²
  std::vector<formats::StampedPose> truth;  // map_from_base at 200 Hz (truth world frame)
};

Eigen::Isometry3d SyntheticMapFromBase(const SyntheticRunOptions& o, double t);
SyntheticRun MakeSyntheticRun(const SyntheticRunOptions& o);

}  // namespace hm::test
