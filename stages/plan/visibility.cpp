#include "stages/plan/visibility.h"

#include <algorithm>
#include <cmath>

#include "stages/common/geometry.h"

namespace hm::plan {

double ExpectedSpacing(const ScannerModel& m, double range_m, double incidence_rad) {
  return range_m * m.angular_step_deg * kDeg / std::max(std::cos(incidence_rad), 1e-9);
}

bool GeometryCovers(const ScannerModel& m, const Eigen::Vector3d& sensor, const Eigen::Vector3d& p,
                    const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = p - sensor;
  const double r = d.norm();
  if (r < m.range_min_m || r > m.range_max_m) return false;
  // Blind cone: the angle between the ray and straight down.
  const double from_down = std::acos(std::clamp(-d.z() / r, -1.0, 1.0));
  if (from_down < m.blind_cone_half_angle_deg * kDeg) return false;
  const double incidence = std::acos(std::clamp(std::abs(d.dot(n)) / r, 0.0, 1.0));
  if (incidence > m.max_incidence_deg * kDeg) return false;
  return ExpectedSpacing(m, r, incidence) <= m.max_point_spacing_m;
}

std::vector<std::vector<int>> ComputeVisibility(const ScannerModel& m, const VoxelGrid& grid,
                                                const std::vector<Eigen::Vector3d>& sensors,
                                                const std::vector<SurfaceSample>& samples) {
  std::vector<std::vector<int>> out(sensors.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long c = 0; c < long(sensors.size()); ++c) {
    const Eigen::Vector3d& s = sensors[size_t(c)];
    std::vector<int>& cov = out[size_t(c)];
    for (size_t k = 0; k < samples.size(); ++k) {
      const SurfaceSample& q = samples[k];
      // The sample must face the sensor: normals point to the side the mobile run saw.
      if ((s - q.p).dot(q.n) <= 0) continue;
      if (!GeometryCovers(m, s, q.p, q.n)) continue;
      // A grazing ray runs along its own surface's voxels for margin / cos i before it arrives.
      const double cos_i = std::abs((q.p - s).normalized().dot(q.n));
      const double stop = m.occlusion_margin_m / std::max(cos_i, 0.25);
      if (grid.Blocked(s, q.p, stop)) continue;
      cov.push_back(int(k));
    }
  }
  return out;
}

}  // namespace hm::plan
