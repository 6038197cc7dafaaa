#include "stages/common/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "formats/session.h"

namespace hm {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Isometry3d MakeIsometry(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = ExpSO3(rotvec);
  T.translation() = t;
  return T;
}

double RotationAngle(const Isometry3d& a, const Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double TranslationDistance(const Isometry3d& a, const Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

Isometry3d Interpolate(const Isometry3d& a, const Isometry3d& b, double s) {
  Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Isometry3d T = Isometry3d::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  return T;
}

Isometry3d BaseFromLidar(const Isometry3d& base_from_yaw, const Isometry3d& yaw_from_pitch,
                         const Isometry3d& pitch_from_lidar, double pitch_rad, double yaw_rad) {
  Isometry3d Rz = Isometry3d::Identity(), Ry = Isometry3d::Identity();
  Rz.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Ry.linear() = Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return base_from_yaw * Rz * yaw_from_pitch * Ry * pitch_from_lidar;
}

bool InPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool in = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

bool InRoi(const formats::Roi& roi, const Eigen::Vector3d& p, double margin) {
  if (!roi.present) return true;
  if (p.z() < roi.z_min - margin || p.z() > roi.z_max + margin) return false;
  const Eigen::Vector2d q = p.head<2>();
  if (InPolygon(roi.polygon, q)) return true;
  double d2 = std::numeric_limits<double>::infinity();
  const size_t n = roi.polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = roi.polygon[i];
    const Eigen::Vector2d ab = roi.polygon[j] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    d2 = std::min(d2, (a + t * ab - q).squaredNorm());
  }
  return d2 <= margin * margin;
}

}  // namespace hm
