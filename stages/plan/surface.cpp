#include "stages/plan/surface.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "stages/common/geometry.h"

namespace hm::plan {
namespace {

using Key = std::tuple<int, int, int>;

Key KeyOf(const Eigen::Vector3d& p, double cell) {
  return {int(std::floor(p.x() / cell)), int(std::floor(p.y() / cell)),
          int(std::floor(p.z() / cell))};
}

struct KeyHash {
  size_t operator()(const Key& k) const {
    return size_t(std::get<0>(k)) * 73856093u ^ size_t(std::get<1>(k)) * 19349663u ^
           size_t(std::get<2>(k)) * 83492791u;
  }
};

}  // namespace

double DistanceToPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (InPolygon(poly, p)) return 0;
  double best = 1e300;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d ab = poly[i] - poly[j];
    const double s =
        std::clamp((p - poly[j]).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (poly[j] + s * ab - p).norm());
  }
  return best;
}

bool RoiPrism::Contains(const Eigen::Vector3d& p) const {
  return p.z() >= z_min && p.z() <= z_max && InPolygon(polygon, p.head<2>());
}

std::vector<SurfaceSample> SampleSurface(const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<Eigen::Vector3d>& origins,
                                         const RoiPrism& roi, const SurfaceOptions& o) {
  // Cells of the ROI points (ordered map: deterministic sample order).
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), view = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::map<Key, Cell> cells;
  // Neighbour hash over all points near the ROI for the normal fits.
  std::unordered_map<Key, std::vector<int>, KeyHash> near;
  const double r = o.normal_radius_m;
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& p = points[k];
    if (p.z() < roi.z_min - r || p.z() > roi.z_max + r ||
        DistanceToPolygon(roi.polygon, p.head<2>()) > r) {
      continue;
    }
    near[KeyOf(p, r)].push_back(int(k));
    if (!roi.Contains(p)) continue;
    Cell& c = cells[KeyOf(p, o.spacing_m)];
    c.sum += p;
    c.view += (origins[k] - p).normalized();
    ++c.count;
  }
  std::vector<SurfaceSample> out;
  for (const auto& [key, c] : cells) {
    if (c.count < o.min_points) continue;
    SurfaceSample s;
    s.p = c.sum / c.count;
    s.points = c.count;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    int n = 0;
    const auto [kx, ky, kz] = KeyOf(s.p, r);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = near.find({kx + dx, ky + dy, kz + dz});
          if (it == near.end()) continue;
          for (int k : it->second) {
            const Eigen::Vector3d& q = points[size_t(k)];
            if ((q - s.p).squaredNorm() > r * r) continue;
            mean += q;
            cov += q * q.transpose();
            ++n;
          }
        }
      }
    }
    if (n < 3) continue;
    mean /= n;
    cov = cov / n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    s.n = es.eigenvectors().col(0);  // smallest eigenvalue: the plane normal
    if (s.n.dot(c.view) < 0) s.n = -s.n;
    out.push_back(s);
  }
  return out;
}

}  // namespace hm::plan
