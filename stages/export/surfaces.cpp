#include "stages/export/surfaces.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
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
  const std::vector<int>& caller = tree.leaf_order();
  const double max_sq = radius_m * radius_m;
  // Queries in leaf order: consecutive queries are neighbours in space, and the last query's
  // k points all lie within its k-th distance + the step between the two queries of this one
  // (triangle inequality). That bound prunes the tree search to a few leaves; it is exact.
  // On the 29.5 M-point demo fine map (load ≈ 3.5) the pass took 140 s before, 65 s after.
#pragma omp parallel
  {
    std::vector<int> idx(static_cast<size_t>(k));
    std::vector<double> dist(static_cast<size_t>(k));
    Eigen::Vector3d last_q = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    double last_kth = std::numeric_limits<double>::infinity();  // [m]
#pragma omp for schedule(dynamic, 4096)
    for (long lp = 0; lp < static_cast<long>(points.size()); ++lp) {
      const Eigen::Vector3d& q = leaf_points[static_cast<size_t>(lp)];
      const double sure = last_kth + (q - last_q).norm();
      const double bound = std::min(max_sq, sure * sure * (1 + 1e-9) + 1e-18);
      const int found = tree.KNearest(q, k, bound, idx.data(), dist.data());
      last_q = q;
      last_kth = found == k ? std::sqrt(dist[k - 1]) : std::numeric_limits<double>::infinity();
      const size_t i = static_cast<size_t>(caller[static_cast<size_t>(lp)]);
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
