// The coarse odometry driver: per LiDAR frame, propagate the IESKF with the IMU up to the
// frame's last point, undistort every point by back-propagation to that instant (FAST-LIO2
// §IV-C), downsample, run the iterated point-to-plane update against the voxel map and insert
// the registered points. Mode lidar_only runs the same code without IMU: constant-velocity
// prediction and deskew (KISS-ICP style), a weak prior on the predicted pose. Pure: no I/O.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "formats/session.h"
#include "stages/coarse/coarse.h"
#include "stages/coarse/ieskf.h"
#include "stages/coarse/voxel_map.h"
#include "stages/coarse/worker_pool.h"

namespace hm::coarse {

struct LidarFrame {
  double stamp = 0;                  // session clock of the frame [s]
  std::vector<Eigen::Vector3d> xyz;  // lidar frame [m]
  std::vector<float> t;              // per-point time after stamp [s]
  std::vector<float> intensity;      // reflectivity [0, 255]
};

struct FrameResult {
  double stamp = 0;                                                 // pose time [s]
  Eigen::Isometry3d map_from_base = Eigen::Isometry3d::Identity();  // at stamp
  int points_in = 0;                                                // points after the range filter
  int points_used = 0;  // downsampled points offered to the update
  int matched = 0;      // points with a plane in the last iteration
  int iterations = 0;   // iterations of the update
  bool converged = false;
  double rms_residual_m = 0;  // point-to-plane RMS of the matched points [m]
  int degenerate_dims = 0;    // pose directions the LiDAR did not constrain [-]
  double min_eigenvalue = 0;  // smallest eigenvalue of the point-to-plane information [-]
  // The frame's undistorted points (after the range filter) in the map frame, and theirs
  // intensities, for the output map.
  std::vector<Eigen::Vector3d> map_points;
  std::vector<float> intensity;
};

// A pose sample of the sensor motion within a frame: pose(τ) = (R Exp(ω(τ−t)), p + v(τ−t) +
// ½a(τ−t)²), the IMU integration of FAST-LIO2's back-propagation.
struct MotionSample {
  double t = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // map_from_imu
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // map [m/s]
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // map acceleration incl. gravity [m/s²]
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // body rate, bias-corrected [rad/s]
};
// map_from_imu at time tau from the latest sample at or before tau (or the first one).
Eigen::Isometry3d PoseAt(const std::vector<MotionSample>& motion, double tau);

// Undistorts points (lidar frame, times stamp + t) into the IMU frame at `end` (map_from_imu),
// on the pool's threads when one is given.
std::vector<Eigen::Vector3d> Undistort(const std::vector<Eigen::Vector3d>& pts_lidar,
                                       const std::vector<double>& times,
                                       const std::vector<MotionSample>& motion,
                                       const Eigen::Isometry3d& imu_from_lidar,
                                       const Eigen::Isometry3d& map_from_imu_end,
                                       WorkerPool* pool = nullptr);

class Odometry {
 public:
  // imu: accelerations in m/s², sorted; ignored (may be empty) in mode lidar_only. Throws
  // DataError (no file name) when the static initialization fails.
  Odometry(const CoarseOptions& o, const Eigen::Isometry3d& base_from_lidar,
           const Eigen::Isometry3d& lidar_from_imu, std::vector<formats::ImuSample> imu);

  // Frames must come in time order. Throws DataError when the IMU does not cover the frame.
  FrameResult Process(const LidarFrame& f);

  const ImuInit& init() const { return init_; }
  const NavState& state() const { return filter_.state(); }
  const VoxelMap& map() const { return map_; }

 private:
  void PropagateTo(double t_end, std::vector<MotionSample>* motion);
  void PredictConstantVelocity(double t_end, std::vector<MotionSample>* motion);
  Eigen::Isometry3d MapFromImu() const;

  const CoarseOptions& o_;
  bool use_imu_;
  Eigen::Isometry3d base_from_imu_, imu_from_lidar_;
  std::vector<formats::ImuSample> imu_;
  ImuInit init_;
  Ieskf filter_;
  VoxelMap map_;
  WorkerPool pool_;
  bool started_ = false;
  double t_state_ = 0;   // time of the filter state [s]
  size_t imu_next_ = 0;  // first IMU sample after t_state_
  // Last two frame-end poses (map_from_imu) for the constant-velocity model.
  std::vector<std::pair<double, Eigen::Isometry3d>> history_;
};

// Mode external: the points of a frame undistorted with a given trajectory (map_from_base at
// any time, e.g. interpolated TUM), into the map frame. Fills everything but the update.
FrameResult MapWithTrajectory(const LidarFrame& f, const CoarseOptions& o,
                              const Eigen::Isometry3d& base_from_lidar,
                              const std::function<Eigen::Isometry3d(double)>& map_from_base);

}  // namespace hm::coarse
