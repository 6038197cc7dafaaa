#include "stages/common/kdtree.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace hm {
namespace {

// Whether the ball of squared radius r2 about q lies inside the box [lo, hi].
template <typename Cell>
bool BallInCell(const Cell& c, const Eigen::Vector3d& q, double r2) {
  for (int a = 0; a < 3; ++a) {
    const double below = q[a] - c.lo[a], above = c.hi[a] - q[a];
    if (below < 0.0 || above < 0.0 || below * below < r2 || above * above < r2) return false;
  }
  return true;
}

}  // namespace

KdTree3d::KdTree3d(const std::vector<Eigen::Vector3d>& points, int leaf_size) {
  if (leaf_size < 1) throw std::invalid_argument("KdTree3d: leaf_size must be >= 1");
  std::vector<int> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  // A balanced tree has about 2n/leaf_size nodes; reserving avoids regrowth during Build.
  nodes_.reserve(2 * points.size() / static_cast<size_t>(leaf_size) + 1);
  // Build partitions `order` (indices into the caller's array) in place; the points are then
  // copied in that order so that each leaf is one contiguous run.
  points_ = points;
  leaf_of_.resize(points.size());
  parent_.reserve(nodes_.capacity());
  cells_.reserve(nodes_.capacity());
  const double inf = std::numeric_limits<double>::infinity();
  if (!order.empty()) {
    Build(&order, 0, static_cast<int>(order.size()), leaf_size, -1, Eigen::Vector3d::Constant(-inf),
          Eigen::Vector3d::Constant(inf));
  }
  for (size_t i = 0; i < order.size(); ++i) points_[i] = points[order[i]];
  original_index_ = std::move(order);
}

int KdTree3d::Build(std::vector<int>* order, int begin, int end, int leaf_size, int parent,
                    const Eigen::Vector3d& cell_lo, const Eigen::Vector3d& cell_hi) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{0.0, -1, begin, end});
  cells_.push_back(Cell{cell_lo, cell_hi});
  parent_.push_back(parent);
  auto make_leaf = [&] {
    for (int i = begin; i < end; ++i) leaf_of_[static_cast<size_t>(i)] = id;
    return id;
  };
  if (end - begin <= leaf_size) return make_leaf();

  // Split the widest axis of the bounding box at the median: balanced depth, and cells that
  // stay roughly cubic so that the ball-overlap test prunes well.
  Eigen::Vector3d lo = points_[(*order)[begin]], hi = lo;
  for (int i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(points_[(*order)[i]]);
    hi = hi.cwiseMax(points_[(*order)[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  if (hi[axis] == lo[axis]) return make_leaf();  // all points coincide

  const int mid = begin + (end - begin) / 2;
  auto first = order->begin();
  std::nth_element(first + begin, first + mid, first + end,
                   [&](int a, int b) { return points_[a][axis] < points_[b][axis]; });
  const double split = points_[(*order)[mid]][axis];
  Eigen::Vector3d left_hi = cell_hi, right_lo = cell_lo;
  left_hi[axis] = split;
  right_lo[axis] = split;
  const int left = Build(order, begin, mid, leaf_size, id, cell_lo, left_hi);
  const int right = Build(order, mid, end, leaf_size, id, right_lo, cell_hi);
  nodes_[id] = Node{split, axis, left, right};
  return id;
}

bool KdTree3d::Nearest(const Eigen::Vector3d& query, double max_sq_dist, int hint, int* index,
                       double* sq_dist) const {
  if (nodes_.empty()) return false;
  double best_sq = max_sq_dist;
  int best = -1;
  int start = 0;
  if (hint >= 0 && static_cast<size_t>(hint) < points_.size()) {
    const double d = (points_[hint] - query).squaredNorm();
    if (d < best_sq) {
      best_sq = d;
      best = hint;
      // Any closer point lies in the ball through the hint. Climb from the hint's leaf to the
      // first cell that holds that whole ball and search only below it: once the pose
      // settles, that is the leaf or a node just above it instead of the root.
      start = leaf_of_[static_cast<size_t>(hint)];
      while (start != 0 && !BallInCell(cells_[static_cast<size_t>(start)], query, d)) {
        start = parent_[static_cast<size_t>(start)];
      }
    }
  }
  // The query lies inside the start cell (the root's is all of space): distance 0 to it.
  Eigen::Vector3d off = Eigen::Vector3d::Zero();
  SearchNearest(start, query, 0.0, &off, &best_sq, &best);
  if (best < 0) return false;
  *index = best;
  *sq_dist = best_sq;
  return true;
}

void KdTree3d::SearchNearest(int node, const Eigen::Vector3d& q, double rd, Eigen::Vector3d* off,
                             double* best_sq, int* best) const {
  const Node& n = nodes_[node];
  if (n.axis < 0) {
    for (int i = n.left; i < n.right; ++i) {
      const double d = (points_[i] - q).squaredNorm();
      if (d < *best_sq) {
        *best_sq = d;
        *best = i;
      }
    }
    return;
  }
  const double diff = q[n.axis] - n.split;
  const int near = diff < 0.0 ? n.left : n.right;
  const int far = diff < 0.0 ? n.right : n.left;
  SearchNearest(near, q, rd, off, best_sq, best);
  // The far cell is at least as far as its bounding box; replace this axis's offset by the
  // distance to the splitting plane.
  const double old = (*off)[n.axis];
  const double far_rd = rd - old * old + diff * diff;
  if (far_rd < *best_sq) {
    (*off)[n.axis] = diff;
    SearchNearest(far, q, far_rd, off, best_sq, best);
    (*off)[n.axis] = old;
  }
}

int KdTree3d::KNearest(const Eigen::Vector3d& query, int k, double max_sq_dist, int* indices,
                       double* sq_dists) const {
  if (nodes_.empty() || k <= 0) return 0;
  int count = 0;
  Eigen::Vector3d off = Eigen::Vector3d::Zero();
  SearchK(0, query, 0.0, &off, k, max_sq_dist, &count, indices, sq_dists);
  return count;
}

void KdTree3d::SearchK(int node, const Eigen::Vector3d& q, double rd, Eigen::Vector3d* off, int k,
                       double bound, int* count, int* idx, double* dist) const {
  const Node& n = nodes_[node];
  if (n.axis < 0) {
    for (int i = n.left; i < n.right; ++i) {
      const double d = (points_[i] - q).squaredNorm();
      if (d >= (*count < k ? bound : dist[k - 1])) continue;
      // Insertion into the sorted candidate list; k is small (≈10–20) so this beats a heap.
      int pos = *count < k ? (*count)++ : k - 1;
      while (pos > 0 && dist[pos - 1] > d) {
        dist[pos] = dist[pos - 1];
        idx[pos] = idx[pos - 1];
        --pos;
      }
      dist[pos] = d;
      idx[pos] = i;
    }
    return;
  }
  const double diff = q[n.axis] - n.split;
  const int near = diff < 0.0 ? n.left : n.right;
  const int far = diff < 0.0 ? n.right : n.left;
  SearchK(near, q, rd, off, k, bound, count, idx, dist);
  const double old = (*off)[n.axis];
  const double far_rd = rd - old * old + diff * diff;
  if (far_rd < (*count < k ? bound : dist[k - 1])) {
    (*off)[n.axis] = diff;
    SearchK(far, q, far_rd, off, k, bound, count, idx, dist);
    (*off)[n.axis] = old;
  }
}

}  // namespace hm
