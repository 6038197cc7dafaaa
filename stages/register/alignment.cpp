// Closed-form and statistical parts of register: Umeyama, nearest-neighbour residuals,
// voxel downsampling, quantiles.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "stages/common/kdtree.h"
#include "stages/register/register.h"

namespace hm::reg {

Eigen::Isometry3d UmeyamaRigid(const Points& src, const Points& dst) {
  if (src.size() != dst.size() || src.size() < 3) {
    throw DataError("control points: need at least 3 pairs, got " +
                    std::to_string(std::min(src.size(), dst.size())));
  }
  Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
  for (size_t i = 0; i < src.size(); ++i) {
    a.col(i) = src[i];
    b.col(i) = dst[i];
  }
  // Collinear (or coincident) points leave the rotation about their line free.
  const Eigen::Matrix3Xd centred = a.colwise() - a.rowwise().mean();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(centred * centred.transpose());
  const Eigen::Vector3d s = svd.singularValues();
  if (s(1) <= 1e-9 * std::max(1.0, s(0))) {
    throw DataError("control points: the map points are collinear; the rotation is undefined");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = Eigen::umeyama(a, b, false);
  return T;
}

std::vector<double> NearestDistances(const Points& target, const Points& source, int threads,
                                     double max_distance_m) {
  std::vector<double> d(source.size(), std::numeric_limits<double>::infinity());
  if (target.empty() || source.empty()) return d;
  // Leaves of a dozen points: the trade the tree's author recommends (kdtree.h).
  const int leaf_size = 12;
  const KdTree3d tree(target, leaf_size);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < long(source.size()); ++i) {
    int idx = -1;
    double sq = 0;
    if (tree.Nearest(source[size_t(i)], max_distance_m * max_distance_m, -1, &idx, &sq)) {
      d[size_t(i)] = std::sqrt(sq);
    }
  }
  return d;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
  const size_t lo = size_t(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

ResidualStats Residuals(const std::vector<double>& distances, double overlap_distance_m) {
  ResidualStats r;
  r.points = distances.size();
  std::vector<double> in;
  for (double x : distances) {
    if (x <= overlap_distance_m) in.push_back(x);
  }
  r.overlapping = in.size();
  r.overlap = r.points ? double(r.overlapping) / double(r.points) : 0.0;
  if (in.empty()) return r;
  double sum = 0, sq = 0;
  for (double x : in) {
    sum += x;
    sq += x * x;
  }
  r.mean_m = sum / double(in.size());
  r.rmse_m = std::sqrt(sq / double(in.size()));
  r.median_m = Quantile(in, 0.5);
  r.p95_m = Quantile(in, 0.95);
  r.max_m = *std::max_element(in.begin(), in.end());
  return r;
}

Points Downsample(const Points& p, double voxel_m, const Eigen::Matrix3d& grid_from_cloud) {
  if (!(voxel_m > 0)) throw std::invalid_argument("Downsample: voxel size must be > 0");
  if (p.empty()) return {};
  Eigen::Vector3d lo = grid_from_cloud * p[0];
  for (const auto& x : p) lo = lo.cwiseMin(grid_from_cloud * x);
  // 21 bits per axis in one 64-bit key; sorting the keys groups each voxel's points.
  std::vector<std::pair<uint64_t, size_t>> keys(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d g = ((grid_from_cloud * p[i] - lo) / voxel_m).array().floor();
    if ((g.array() >= double(1 << 21)).any()) {
      throw std::invalid_argument("Downsample: the cloud spans more than 2^21 voxels");
    }
    keys[i] = {(uint64_t(g.x()) << 42) | (uint64_t(g.y()) << 21) | uint64_t(g.z()), i};
  }
  std::sort(keys.begin(), keys.end());
  Points out;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (; j < keys.size() && keys[j].first == keys[i].first; ++j) s += p[keys[j].second];
    out.push_back(s / double(j - i));
    i = j;
  }
  return out;
}

Points Downsample(const Points& p, double voxel_m) {
  return Downsample(p, voxel_m, Eigen::Matrix3d::Identity());
}

}  // namespace hm::reg
