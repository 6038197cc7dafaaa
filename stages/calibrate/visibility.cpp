// Which LiDAR edge points the camera sees. The LiDAR and the camera look from different places
// (camera_from_lidar's translation, ~8 cm on the seed rig), so a point on the far side of a
// depth step that the LiDAR sees may lie behind the foreground from the camera: in the image it
// projects onto the foreground object, beside the occluding contour, and pulls the fit along
// the baseline, always the same way in the camera frame. The stitched cloud, moved into the
// camera frame, gives a coarse depth buffer over the viewing sphere; a point farther than the
// nearest return of its cell (by the relative tolerance) is hidden.
#include <algorithm>
#include <cmath>
#include <limits>

#include "stages/calibrate/core.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

struct SphereGrid {
  int rows, cols;
  double cell;  // [rad]
  // −1 when the point is at the camera's centre.
  long Of(const Eigen::Vector3d& pc, double* range) const {
    *range = pc.norm();
    if (!(*range > 1e-6)) return -1;
    const double th = std::acos(std::clamp(pc.z() / *range, -1.0, 1.0));
    const double ph = std::atan2(pc.y(), pc.x()) + M_PI;
    const int r = std::min(rows - 1, int(th / cell));
    const int c = (int(ph / cell) % cols + cols) % cols;
    return long(r) * cols + c;
  }
};

}  // namespace

std::vector<char> VisibleFromCamera(const std::vector<Eigen::Vector3f>& cloud,
                                    const std::vector<Eigen::Vector3d>& points,
                                    const Eigen::Isometry3d& camera_from_lidar, double cell_deg,
                                    double tolerance) {
  std::vector<char> visible(points.size(), 1);
  if (cloud.empty() || !(cell_deg > 0)) return visible;
  const double cell = cell_deg * kDeg;
  const SphereGrid g{int(std::ceil(M_PI / cell)), int(std::ceil(2 * M_PI / cell)), cell};
  std::vector<float> nearest(size_t(g.rows) * g.cols, std::numeric_limits<float>::infinity());
  const Eigen::Matrix3d R = camera_from_lidar.linear();
  const Eigen::Vector3d t = camera_from_lidar.translation();
  for (const auto& p : cloud) {
    double range;
    const long k = g.Of(R * p.cast<double>() + t, &range);
    if (k >= 0) nearest[size_t(k)] = std::min(nearest[size_t(k)], float(range));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    double range;
    const long k = g.Of(R * points[i] + t, &range);
    if (k >= 0 && range > double(nearest[size_t(k)]) * (1 + tolerance)) visible[i] = 0;
  }
  return visible;
}

}  // namespace hm::calibrate
