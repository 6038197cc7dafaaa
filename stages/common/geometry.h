// SE(3) helpers shared by the stages (FRAMES.md: a_from_b maps points of frame b into a).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace hm {

using Isometry3d = Eigen::Isometry3d;

// Radians per degree; one definition for every file (a unity build merges files).
inline constexpr double kDeg = M_PI / 180.0;

// so(3) exponential / logarithm (rotation vector ↔ rotation matrix).
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);
// SE(3) from a 6-vector [rotation vector; translation] (translation not coupled to rotation).
Isometry3d MakeIsometry(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& t);
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// Angle of the relative rotation between a and b [rad].
double RotationAngle(const Isometry3d& a, const Isometry3d& b);
// Distance between the translations of a and b [m].
double TranslationDistance(const Isometry3d& a, const Isometry3d& b);
// Interpolates between poses (slerp on rotation, linear on translation), s in [0, 1].
Isometry3d Interpolate(const Isometry3d& a, const Isometry3d& b, double s);
// Gimbal kinematics (FRAMES.md): base_from_lidar(pitch, yaw) =
//   base_from_yaw · Rz(yaw) · yaw_from_pitch · Ry(pitch) · pitch_from_lidar   (angles in rad).
Isometry3d BaseFromLidar(const Isometry3d& base_from_yaw, const Isometry3d& yaw_from_pitch,
                         const Isometry3d& pitch_from_lidar, double pitch_rad, double yaw_rad);

}  // namespace hm
