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
#include "stages/common/gicp_parallel.h"
#include "stages/common/kdtree.h"

namespace hm {
namespace {

// Leaves of 12 points: the tree is shallow enough and a leaf still fits a few cache lines.
constexpr int kLeafSize = 12;
// Leaves per parallel chunk (~200 points): coarse enough that handing out chunks costs
// nothing, fine enough that a thread preempted on a shared machine leaves little behind.
constexpr int kLeavesPerChunk = 16;
// How far beyond the leaf centre's k-th neighbour distance the shared candidate list reaches
// (PrepareLeaf): larger lists cost every point more, smaller ones send more points to a tree
// query of their own. 1.2 measured best on the benchmark clouds.
constexpr double kReach = 1.2;

// Per-thread buffers of the k-neighbour pass, reused from leaf to leaf (no allocation once
// they have grown to a leaf's candidate count).
struct NeighbourScratch {
  std::vector<int> candidates;      // positions near the leaf
  std::vector<double> x, y, z, sq;  // their coordinates, and squared distances to a point
  std::vector<std::pair<double, int>> within;  // (squared distance, position) inside a bound
  std::vector<int> knn_idx;
  std::vector<double> knn_sq;
  double r_estimate = 0.0;  // the k-th neighbour distance near the last leaf; 0: unknown
  Eigen::Vector3d last_point = Eigen::Vector3d::Zero();  // the last point done in this chunk
  double last_kth_sq = -1.0;                             // its k-th squared distance; < 0: none
};

// Grows a squared radius by a relative and absolute margin, so that rounding in the distance
// sums never drops a point that lies exactly on a bound derived by the triangle inequality.
double Padded(double r) { return r * r * (1.0 + 1e-9) + 1e-12; }

// Covariance and normal of every point of one leaf from its k nearest neighbours (self
// included), plus those neighbours and the k-th squared distance for KdTree3d::SetNeighbours.
//
// The leaf's points share one candidate search: with c the centre of the leaf's box, ρ the
// largest |p − c| and r_c (about) the k-th neighbour distance of c, one radius query gathers every
// point within D = kReach·r_c + ρ of c, so for each leaf point p the short list holds every
// point within R_p = D − |p − c| ≥ kReach·r_c of p. Whenever at least k of them lie within R_p,
// p's k nearest are among them and p picks them by brute force, far cheaper than a tree
// descent per point; otherwise (a sparse edge) p gets an exact tree query of its own.
void PrepareLeaf(const KdTree3d& tree, int leaf, int k, double eps, NeighbourScratch* s,
                 std::vector<Eigen::Matrix3d>* covariances, std::vector<Eigen::Vector3d>* normals,
                 std::vector<int>* neighbours, std::vector<double>* kth_sq) {
  const std::vector<Eigen::Vector3d>& pts = tree.points();
  const int begin = tree.leaf_begin(leaf), end = tree.leaf_begin(leaf + 1);
  Eigen::Vector3d lo = pts[begin], hi = lo;
  for (int i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  }
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  double rho_sq = 0.0;
  for (int i = begin; i < end; ++i) rho_sq = std::max(rho_sq, (pts[i] - c).squaredNorm());
  s->knn_idx.resize(static_cast<size_t>(k));
  s->knn_sq.resize(static_cast<size_t>(k));
  const double inf = std::numeric_limits<double>::infinity();
  // r_c need not be exact: any reach is correct (points it leaves short of k get a tree query
  // of their own), it only sets the cost. The previous leaf of the chunk (its neighbour in
  // space) gives a good value for free; the first leaf of a chunk asks the tree.
  if (!(s->r_estimate > 0.0)) {
    const int found = tree.KNearest(c, k, inf, s->knn_idx.data(), s->knn_sq.data());
    s->r_estimate = std::sqrt(s->knn_sq[static_cast<size_t>(found - 1)]);
  }
  const double r_c = s->r_estimate;
  const double reach = kReach * r_c + std::sqrt(rho_sq);
  double kth_sum = 0.0;
  s->candidates.clear();
  tree.Radius(c, Padded(reach), &s->candidates);
  const size_t m = s->candidates.size();
  s->x.resize(m);
  s->y.resize(m);
  s->z.resize(m);
  s->sq.resize(m);
  for (size_t j = 0; j < m; ++j) {
    const Eigen::Vector3d& p = pts[static_cast<size_t>(s->candidates[j])];
    s->x[j] = p.x();
    s->y[j] = p.y();
    s->z[j] = p.z();
  }
  s->within.resize(std::max(m, static_cast<size_t>(k)));
  std::pair<double, int>* within = s->within.data();
  // Branch-free compaction of the candidates closer than sqrt(bound) to the current point.
  auto compact = [&](double bound) {
    size_t count = 0;
    for (size_t j = 0; j < m; ++j) {
      within[count] = {s->sq[j], s->candidates[j]};
      count += s->sq[j] < bound ? 1 : 0;
    }
    return count;
  };
  double guess = r_c * r_c;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3d& p = pts[i];
    // Plain arrays, one pass: the compiler vectorizes the distance loop.
    const double px = p.x(), py = p.y(), pz = p.z();
    const double *x = s->x.data(), *y = s->y.data(), *z = s->z.data();
    double* sq = s->sq.data();
    for (size_t j = 0; j < m; ++j) {
      const double dx = x[j] - px, dy = y[j] - py, dz = z[j] - pz;
      sq[j] = dx * dx + dy * dy + dz * dz;
    }
    // The radius the list covers about p, shrunk by the rounding margin of Padded.
    const double covered = reach - (p - c).norm();
    const double covered_sq = covered > 0.0 ? covered * covered * (1.0 - 1e-9) : 0.0;
    // Selecting k from everything within R_p costs more than the distances. Neighbour
    // distances vary slowly, so 1.2× the last point's k-th squared distance usually holds k
    // already (any radius that holds k holds the k nearest). The second try is a radius sure
    // to hold k: the last point's k lie within its k-th distance + |p − p_last| of p
    // (triangle inequality), or R_p if that is smaller; the tree is the last resort.
    const double sure_sq = s->last_kth_sq >= 0.0
                               ? Padded(std::sqrt(s->last_kth_sq) + (p - s->last_point).norm())
                               : inf;
    size_t num_within = compact(std::min(1.2 * guess, covered_sq));
    if (num_within < static_cast<size_t>(k)) num_within = compact(std::min(sure_sq, covered_sq));
    if (num_within < static_cast<size_t>(k)) {
      num_within =
          static_cast<size_t>(tree.KNearest(p, k, sure_sq, s->knn_idx.data(), s->knn_sq.data()));
      if (num_within < static_cast<size_t>(k)) {  // only without a last point
        num_within =
            static_cast<size_t>(tree.KNearest(p, k, inf, s->knn_idx.data(), s->knn_sq.data()));
      }
      for (size_t j = 0; j < num_within; ++j) within[j] = {s->knn_sq[j], s->knn_idx[j]};
    } else {
      // The k smallest (ties broken by position, so the set is well defined).
      std::nth_element(within, within + (k - 1), within + num_within);
    }
    const std::pair<double, int>* nb = within;
    const int cnt = std::min(k, static_cast<int>(num_within));
    guess = 0.0;  // the k-th squared distance: the largest of the k
    // Moments about p itself: small offsets keep the one-pass formula accurate.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int* nb_out = neighbours->data() + static_cast<size_t>(i) * static_cast<size_t>(k);
    for (int j = 0; j < cnt; ++j) {
      const Eigen::Vector3d d = pts[static_cast<size_t>(nb[j].second)] - p;
      sum += d;
      outer.noalias() += d * d.transpose();
      nb_out[j] = nb[j].second;
      guess = std::max(guess, nb[j].first);
    }
    const Eigen::Vector3d mean = sum / cnt;
    const Eigen::Matrix3d cov = outer / cnt - mean * mean.transpose();
    // GICP's plane model (Segal et al. §III-B): keep the neighbourhood's axes, replace its
    // spread by (ε, 1, 1) so every point looks like a patch of a plane, whatever the range
    // and density. With the normal n (the smallest eigenvalue's axis, column 0 as they come
    // sorted ascending), V·diag(ε, 1, 1)·Vᵀ = I − (1 − ε)·n·nᵀ.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    const Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
    (*covariances)[static_cast<size_t>(i)] =
        Eigen::Matrix3d::Identity() - (1.0 - eps) * n * n.transpose();
    (*normals)[static_cast<size_t>(i)] = n;
    for (int j = cnt; j < k; ++j) nb_out[j] = i;  // (cnt == k whenever size() >= k)
    (*kth_sq)[static_cast<size_t>(i)] = guess;
    kth_sum += guess;
    s->last_point = p;
    s->last_kth_sq = guess;
  }
  s->r_estimate = std::sqrt(kth_sum / (end - begin));
}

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
  covariances_.resize(tree_->size());
  normals_.resize(tree_->size());
  std::vector<int> neighbours(tree_->size() * static_cast<size_t>(k));
  std::vector<double> kth_sq(tree_->size());
  const int num_leaves = tree_->num_leaves();
  const int num_chunks = (num_leaves + kLeavesPerChunk - 1) / kLeavesPerChunk;
  std::vector<NeighbourScratch> scratch(static_cast<size_t>(std::max(1, options.num_threads)));
  gicp_internal::ParallelChunks(options.num_threads, num_chunks, [&](int chunk, int worker) {
    NeighbourScratch& s = scratch[static_cast<size_t>(worker)];
    // A chunk's result must not depend on which thread ran before it.
    s.r_estimate = 0.0;
    s.last_kth_sq = -1.0;
    const int end = std::min(num_leaves, (chunk + 1) * kLeavesPerChunk);
    for (int leaf = chunk * kLeavesPerChunk; leaf < end; ++leaf) {
      PrepareLeaf(*tree_, leaf, k, options.covariance_epsilon, &s, &covariances_, &normals_,
                  &neighbours, &kth_sq);
    }
  });
  tree_->SetNeighbours(k, std::move(neighbours), std::move(kth_sq));
}

size_t GicpCloud::size() const { return tree_->size(); }
const std::vector<Eigen::Vector3d>& GicpCloud::points() const { return tree_->points(); }
const std::vector<int>& GicpCloud::input_index() const { return tree_->leaf_order(); }

GicpCloud::~GicpCloud() = default;
GicpCloud::GicpCloud(GicpCloud&&) noexcept = default;
GicpCloud& GicpCloud::operator=(GicpCloud&&) noexcept = default;

Eigen::Matrix3d ObliqueGrid() {
  // Euler angles with no simple ratio to each other or to a right angle.
  return (Eigen::AngleAxisd(0.6435, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(0.4115, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(0.2618, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size_m) {
  return VoxelDownsample(points, voxel_size_m, Eigen::Matrix3d::Identity());
}

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size_m,
                                             const Eigen::Matrix3d& grid_from_points) {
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
      const double c = std::floor(grid_from_points.row(a).dot(points[i]) * inv);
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
