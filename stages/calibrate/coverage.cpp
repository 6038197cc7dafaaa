// The ring coverage by projected LiDAR edge points (coverage.h).
#include "stages/calibrate/coverage.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

// θ where r(θ) = ρ (the affine left out: it maps circles to near-circles of the same area).
double ThetaAtRadius(const formats::RingIntrinsics& k, double rho) {
  formats::RingIntrinsics round = k;
  round.c = 1;
  round.d = round.e = 0;
  Eigen::Vector3d ray;
  if (!RingCamera(round).Unproject(Eigen::Vector2d(k.u0 + rho, k.v0), &ray)) {
    throw std::runtime_error("coverage: r(theta) does not reach the ring radius " +
                             std::to_string(rho) + " px");
  }
  return std::acos(std::clamp(ray.z() / ray.norm(), -1.0, 1.0));
}

}  // namespace

int RingCoverage::Cell(double theta, double phi) const {
  const double t = (theta / kDeg - theta_min_deg) / (theta_max_deg - theta_min_deg);
  if (!(t >= 0 && t <= 1)) return -1;
  const int b = std::min(bands - 1, int(t * bands));
  double f = (phi + M_PI) / (2 * M_PI);
  f -= std::floor(f);
  const int s = std::min(sectors - 1, int(f * sectors));
  return b * sectors + s;
}

bool RingCoverage::Covered(const Eigen::Vector3d& ray) const {
  const double n = ray.norm();
  if (!(n > 0)) return false;
  const int c = Cell(std::acos(std::clamp(ray.z() / n, -1.0, 1.0)), std::atan2(ray.y(), ray.x()));
  return c >= 0 && covered[size_t(c)];
}

double RingCoverage::BandElevationDeg(int band) const {
  return 90.0 - (theta_min_deg + (band + 0.5) * (theta_max_deg - theta_min_deg) / bands);
}

RingCoverage ComputeCoverage(const std::vector<Eigen::Isometry3d>& lidar_from_ref,
                             const std::vector<Eigen::Vector3d>& points,
                             const std::vector<std::vector<char>>& visible,
                             const formats::Calibration& cal, const CoverageOptions& o) {
  if (o.bands < 1 || o.sectors < 1) throw std::invalid_argument("coverage: bands, sectors < 1");
  RingCoverage c;
  c.bands = o.bands;
  c.sectors = o.sectors;
  const formats::RingIntrinsics& k = cal.intrinsics;
  c.theta_min_deg = ThetaAtRadius(k, cal.image.ring_min_px) / kDeg;
  c.theta_max_deg = ThetaAtRadius(k, cal.image.ring_max_px) / kDeg;
  const size_t n = size_t(o.bands) * size_t(o.sectors);
  c.counts.assign(n, 0);
  const RingCamera cam(k);
  for (size_t view = 0; view < lidar_from_ref.size(); ++view) {
    const Eigen::Isometry3d camera_from_ref = cal.camera_from_lidar * lidar_from_ref[view];
    for (size_t i = 0; i < points.size(); ++i) {
      if (view < visible.size() && !visible[view].empty() && !visible[view][i]) continue;
      const Eigen::Vector3d pc = camera_from_ref * points[i];
      Eigen::Vector2d uv;
      if (!cam.Project(pc, &uv) || !InRing(cal.image, k, uv)) continue;
      const int cell =
          c.Cell(std::acos(std::clamp(pc.z() / pc.norm(), -1.0, 1.0)), std::atan2(pc.y(), pc.x()));
      if (cell >= 0) ++c.counts[size_t(cell)];
    }
  }
  // Pixel area of a cell: ½ (r(θ₁)² − r(θ₀)²) Δφ, shared out over the whole ring.
  const double r0 = cam.Radius(c.theta_min_deg * kDeg);
  const double r1 = cam.Radius(c.theta_max_deg * kDeg);
  c.area.resize(n);
  c.covered.resize(n);
  c.elevation_min_deg = c.elevation_max_deg = NAN;
  for (int b = 0; b < o.bands; ++b) {
    const double t0 = c.theta_min_deg + b * (c.theta_max_deg - c.theta_min_deg) / o.bands;
    const double t1 = t0 + (c.theta_max_deg - c.theta_min_deg) / o.bands;
    const double ra = cam.Radius(t0 * kDeg), rb = cam.Radius(t1 * kDeg);
    const double share = (rb * rb - ra * ra) / (r1 * r1 - r0 * r0) / o.sectors;
    for (int s = 0; s < o.sectors; ++s) {
      const size_t i = size_t(b) * size_t(o.sectors) + size_t(s);
      c.area[i] = share;
      c.covered[i] = c.counts[i] >= o.min_points;
      if (!c.covered[i]) continue;
      c.covered_share += share;
      // Elevation falls as θ grows: band b spans 90 − t1 … 90 − t0.
      if (!(90 - t1 >= c.elevation_min_deg)) c.elevation_min_deg = 90 - t1;
      if (!(90 - t0 <= c.elevation_max_deg)) c.elevation_max_deg = 90 - t0;
    }
  }
  return c;
}

}  // namespace hm::calibrate
