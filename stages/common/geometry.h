// SE(3) helpers shared by the stages (FRAMES.md: a_from_b maps points of frame b into a).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace hm {

namespace formats {
struct Roi;
}

using Isometry3d = Eigen::Isometry3d;

// Radians per degree; one definition for every file (a unity build merges files).
inline constexpr double kDeg = M_PI / 180.0;
// Standard gravity [m/s²] = 1 g (the unit an IMU such as the Mid-360's reports).
inline constexpr double kStandardGravity = 9.80665;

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

// Point in polygon (even-odd rule); the polygon's vertices in order, closed implicitly.
bool InPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);
// Inside the ROI prism grown by `margin` [m]: z within [z_min − margin, z_max + margin] and the
// point inside the polygon or within `margin` of one of its edges (the polygon ⊕ a disk).
// Always true without an ROI. Fine's map crop; metrics crops the coarse map alike.
bool InRoi(const formats::Roi& roi, const Eigen::Vector3d& p, double margin);

}  // namespace hm
