// The iterated error-state Kalman filter of FAST-LIO2 (Xu et al., T-RO 2022, §IV): the state
// is the IMU pose in the map (R, p), velocity, gyro and accelerometer biases and gravity;
// IMU samples propagate it (eq. 2–4, forward propagation), LiDAR point-to-plane residuals
// update it by iterated Gauss-Newton on the error state (eq. 18–19). Gravity is estimated as
// a 3-vector with a tight prior (FAST-LIO2 keeps it on S²); the LiDAR–IMU extrinsic is fixed
// from session.yaml. The error state is ordered δθ, δp, δv, δbg, δba, δg (18 dims).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "formats/session.h"
#include "stages/coarse/coarse.h"
#include "stages/coarse/voxel_map.h"
#include "stages/coarse/worker_pool.h"

namespace hm::coarse {

using Matrix18d = Eigen::Matrix<double, 18, 18>;
using Vector18d = Eigen::Matrix<double, 18, 1>;

struct NavState {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // map_from_imu rotation
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // IMU origin in the map [m]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // velocity in the map [m/s]
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();     // gyro bias [rad/s]
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();     // accelerometer bias [m/s²]
  Eigen::Vector3d g = Eigen::Vector3d::Zero();      // gravity in the map [m/s²]
};

// x ⊞ δ (rotation perturbed on the right) and x ⊟ y.
NavState BoxPlus(const NavState& x, const Vector18d& d);
Vector18d BoxMinus(const NavState& x, const NavState& y);

// Result of the static initialization.
struct ImuInit {
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // [rad/s]
  Eigen::Vector3d mean_acc = Eigen::Vector3d::Zero();   // specific force at rest, imu [m/s²]
  double gyro_std = 0, acc_std = 0;                     // spreads in the window
  int samples = 0;
};

// Mean gyro (bias) and mean specific force (−gravity) over the first init_duration_s of the
// IMU. Throws DataError (without a file name; the adapter adds it) when the window holds too
// few samples or shows motion.
ImuInit StaticInit(const std::vector<formats::ImuSample>& imu, const CoarseOptions& o);

// One point-to-plane match (map frame plane n·x + d = 0, |n| = 1).
struct PlaneMatch {
  bool has_plane = false;  // a plane was fitted
  bool valid = false;      // ... and the residual passed the gates
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double d = 0;
  double residual = 0;  // signed distance of the transformed point [m]
};

// Fits the plane through neighbours (PCA: normal = least-variance direction), its normal
// turned towards the side the neighbours were seen from; false when the points are collinear,
// when the smallest variance exceeds max_flatness × the middle one, or when a neighbour is
// farther than max_residual from the plane.
bool FitPlane(const std::vector<const MapPoint*>& pts, double max_residual, double max_flatness,
              Eigen::Vector3d* normal, double* d);

struct UpdateStats {
  int iterations = 0;
  bool converged = false;
  int matched = 0;            // points with a valid plane in the last iteration
  double rms_residual = 0;    // [m] over matched points
  int degenerate_dims = 0;    // directions of the pose left to the prior in the last iteration
  double min_eigenvalue = 0;  // smallest eigenvalue of HᵀH (unweighted) [-]
};

class Ieskf {
 public:
  Ieskf() = default;
  void Reset(const NavState& x, const Matrix18d& P) {
    x_ = x;
    P_ = P;
  }
  const NavState& state() const { return x_; }
  const Matrix18d& covariance() const { return P_; }
  void set_state(const NavState& x) { x_ = x; }
  void set_covariance(const Matrix18d& P) { P_ = P; }

  // Propagates over dt with the (bias-uncorrected) gyro and accelerometer reading (FAST-LIO2
  // eq. 2–8: mean propagation and P = F P Fᵀ + Q).
  void Propagate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc, double dt,
                 const CoarseOptions& o);

  // Iterated update with points given in the IMU frame at the state's time (undistorted),
  // measured from sensor_imu (the LiDAR origin in the IMU frame). The correspondence search
  // runs on the pool's threads when one is given.
  UpdateStats Update(const std::vector<Eigen::Vector3d>& pts_imu, const Eigen::Vector3d& sensor_imu,
                     const VoxelMap& map, const CoarseOptions& o, WorkerPool* pool = nullptr);

 private:
  NavState x_;
  Matrix18d P_ = Matrix18d::Identity();
};

}  // namespace hm::coarse
