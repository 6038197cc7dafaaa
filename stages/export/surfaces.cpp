#include "stages/export/surfaces.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/common/kdtree.h"

namespace hm::exporter {

PointSurfaces EstimateSurfaces(const std::vector<Eigen::Vector3d>& points, double radius_m, int k) {
  if (k < 1 || k > 255) throw std::invalid_argument("EstimateSurfaces: k must be in 1..255");
  PointSurfaces s;
  s.neighbours.assign(points.size(), 0);
  s.normal.assign(points.size(), Eigen::Vector3f::Zero());
  s.spacing.assign(points.size(), 0.0f);
  if (points.empty()) return s;
  const KdTree3d tree(points, 12);
  const std::vector<Eigen::Vector3d>& leaf_points = tree.points();
  const double max_sq = radius_m * radius_m;
#pragma omp parallel
  {
    std::vector<int> idx(static_cast<size_t>(k));
    std::vector<double> dist(static_cast<size_t>(k));
#pragma omp for schedule(dynamic, 1024)
    for (long li = 0; li < static_cast<long>(points.size()); ++li) {
      const size_t i = static_cast<size_t>(li);
      const int found = tree.KNearest(points[i], k, max_sq, idx.data(), dist.data());
      s.neighbours[i] = static_cast<uint8_t>(found);
      if (found == k) s.spacing[i] = static_cast<float>(std::sqrt(dist[k - 1] / k));
      if (found < 5) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int j = 0; j < found; ++j) mean += leaf_points[static_cast<size_t>(idx[j])];
      mean /= found;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int j = 0; j < found; ++j) {
        const Eigen::Vector3d d = leaf_points[static_cast<size_t>(idx[j])] - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);  // closed form for 3 × 3; ascending eigenvalues
      const Eigen::Vector3d ev = es.eigenvalues();
      if (!(ev[1] > 1e-6 * ev[2]) || ev[0] > 0.25 * ev[1]) continue;  // a line, or no plane
      s.normal[i] = es.eigenvectors().col(0).normalized().cast<float>();
    }
  }
  return s;
}

}  // namespace hm::exporter
