// GicpCloud preparation (covariances and normals from k neighbours) and voxel downsampling.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "stages/common/gicp.h"
#include "stages/common/kdtree.h"

namespace hm {
namespace {

// Leaves of 12 points: the tree is shallow enough and a leaf still fits a few cache lines.
constexpr int kLeafSize = 12;

}  // namespace

GicpCloud::GicpCloud(std::vector<Eigen::Vector3d> points, const GicpOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("GicpCloud: " + why);
  const int k = options.num_neighbors;
  if (points.size() < static_cast<size_t>(k)) {
    throw std::invalid_argument("GicpCloud: " + std::to_string(points.size()) +
                                " points, fewer than num_neighbors = " + std::to_string(k));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("GicpCloud: point " + std::to_string(i) + " is not finite");
    }
  }
  tree_ = std::make_unique<KdTree3d>(points, kLeafSize);
  points = {};  // the tree holds them now, in leaf order
  const std::vector<Eigen::Vector3d>& pts = tree_->points();
  const int n = static_cast<int>(pts.size());
  covariances_.resize(pts.size());
  normals_.resize(pts.size());
  const double eps = options.covariance_epsilon;

#pragma omp parallel num_threads(options.num_threads)
  {
    std::vector<int> idx(k);
    std::vector<double> sq(k);
    // Leaf order: consecutive queries share most of their neighbourhoods, hence the cache,
    // and the previous query's k-th distance r bounds this one's: its k neighbours all lie
    // within r + |p − p_prev| of p (triangle inequality), so the bound never loses a point.
    // Dynamic chunks: on a shared machine a preempted thread's share is taken over by the
    // others instead of holding everyone at the barrier.
    const double inf = std::numeric_limits<double>::infinity();
    int prev = -1;
    double prev_kth = inf;
#pragma omp for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i) {
      double bound = inf;
      if (prev >= 0) {
        const double r = std::sqrt(prev_kth) + (pts[i] - pts[prev]).norm();
        bound = r * r * (1.0 + 1e-9) + 1e-12;  // margin for rounding in the sums above
      }
      int found = tree_->KNearest(pts[i], k, bound, idx.data(), sq.data());
      if (found < k) found = tree_->KNearest(pts[i], k, inf, idx.data(), sq.data());
      prev = i;
      prev_kth = sq[static_cast<size_t>(found - 1)];
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int j = 0; j < found; ++j) mean += pts[idx[j]];
      mean /= found;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int j = 0; j < found; ++j) {
        const Eigen::Vector3d d = pts[idx[j]] - mean;
        cov += d * d.transpose();
      }
      cov /= found;
      // GICP's plane model (Segal et al. §III-B): keep the neighbourhood's axes, replace its
      // spread by (ε, 1, 1) so every point looks like a patch of a plane, whatever the range
      // and density. Eigenvalues come sorted ascending: column 0 is the normal.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      const Eigen::Matrix3d& V = eig.eigenvectors();
      const Eigen::Vector3d diag(eps, 1.0, 1.0);
      covariances_[i] = V * diag.asDiagonal() * V.transpose();
      normals_[i] = V.col(0).normalized();
    }
  }
}

size_t GicpCloud::size() const { return tree_->size(); }
const std::vector<Eigen::Vector3d>& GicpCloud::points() const { return tree_->points(); }
const std::vector<int>& GicpCloud::input_index() const { return tree_->leaf_order(); }

GicpCloud::~GicpCloud() = default;
GicpCloud::GicpCloud(GicpCloud&&) noexcept = default;
GicpCloud& GicpCloud::operator=(GicpCloud&&) noexcept = default;

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size_m) {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m)) {
    throw std::invalid_argument("VoxelDownsample: voxel_size_m must be > 0");
  }
  // Voxel coordinates are packed into one 64-bit key (21 bits per axis, offset to be
  // non-negative) so that a single sort groups each voxel's points.
  constexpr int64_t kHalfRange = int64_t{1} << 20;
  const double inv = 1.0 / voxel_size_m;
  std::vector<std::pair<uint64_t, int>> keyed;
  keyed.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(points[i][a] * inv);
      if (!(c >= -kHalfRange && c < kHalfRange)) {
        throw std::invalid_argument("VoxelDownsample: point " + std::to_string(i) +
                                    " lies beyond 2^20 voxels from the origin (or is NaN)");
      }
      key = (key << 21) | static_cast<uint64_t>(static_cast<int64_t>(c) + kHalfRange);
    }
    keyed.emplace_back(key, static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Vector3d> out;
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (end < keyed.size() && keyed[end].first == keyed[begin].first) {
      sum += points[keyed[end].second];
      ++end;
    }
    out.push_back(sum / static_cast<double>(end - begin));
    begin = end;
  }
  return out;
}

}  // namespace hm
