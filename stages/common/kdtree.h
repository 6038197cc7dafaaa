// A static 3-D k-d tree for the nearest-neighbour work of GICP: one nearest target point per
// source point every iteration, and k neighbours per point for the covariances. Built once,
// then queried concurrently from many threads (queries are const; none allocates, except that
// Radius grows the caller's vector). SetNeighbours, if used, must precede the queries.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hm {

class KdTree3d {
 public:
  // Copies the points in leaf order so that a leaf scan walks contiguous memory; that locality
  // is most of the speed over a pointer-chasing tree. `leaf_size` [points] ≥ 1 bounds how many
  // points a leaf holds (8–16 is a good trade between depth and brute-force scanning).
  KdTree3d(const std::vector<Eigen::Vector3d>& points, int leaf_size);

  size_t size() const { return points_.size(); }
  // The points in leaf order: neighbouring entries are neighbours in space, so work done in
  // this order reuses the cache. Every index the tree takes or returns is a position in this
  // array; leaf_order()[i] is the caller's index of points()[i].
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::vector<int>& leaf_order() const { return original_index_; }

  // The nearest point whose squared distance to `query` is below `max_sq_dist` [m²]. Returns
  // false (and leaves the outputs alone) when there is none that close. `hint` (a position,
  // or −1) is a likely answer, e.g. last iteration's partner: its distance bounds the search from
  // the start and lets the search begin low in the tree once the pose settles. The answer is
  // still the exact nearest point.
  bool Nearest(const Eigen::Vector3d& query, double max_sq_dist, int hint, int* index,
               double* sq_dist) const;

  // Leaves in leaf order: leaf l owns positions [leaf_begin(l), leaf_begin(l + 1)), and
  // leaf_begin(num_leaves()) == size(). Batched queries (e.g. every point's k neighbours)
  // walk them to share one candidate search among a leaf's points.
  int num_leaves() const { return static_cast<int>(leaf_begin_.size()) - 1; }
  int leaf_begin(int leaf) const { return leaf_begin_[static_cast<size_t>(leaf)]; }

  // Appends to `out` the position of every point whose squared distance to `query` is below
  // `max_sq_dist` [m²], in no particular order.
  void Radius(const Eigen::Vector3d& query, double max_sq_dist, std::vector<int>* out) const;

  // Declares each point's k nearest points (self included, any order): `neighbours` holds k
  // positions per position, `kth_sq_dist` each point's squared distance to the farthest of
  // them. With it, Nearest walks from the hint to whichever of its neighbours is closer to the
  // query until none is, and answers without a tree search when that point is closer to the
  // query than half its k-th distance: every point outside its k is then farther (triangle
  // inequality), so the answer stays exact. The k-neighbour pass of a GicpCloud yields this.
  void SetNeighbours(int k, std::vector<int> neighbours, std::vector<double> kth_sq_dist);

  // The k nearest points closer than sqrt(max_sq_dist) [m], ascending by distance, written to
  // indices[0..) and sq_dists[0..) (both with room for k). Returns how many were found. A
  // finite bound known to hold k points (e.g. from a nearby query) prunes the search early.
  int KNearest(const Eigen::Vector3d& query, int k, double max_sq_dist, int* indices,
               double* sq_dists) const;

 private:
  // Inner nodes split on `axis` at `split` (the left child holds coordinates ≤ split, the right
  // ≥ split); leaves (axis < 0) own points [left, right) of the reordered array.
  struct Node {
    double split;
    int axis;
    int left;   // child index (inner) or first point (leaf)
    int right;  // child index (inner) or one past the last point (leaf)
  };

  // A node's cell: the box cut out by the splits above it (unbounded on the outside). Every
  // point of the node's subtree lies in it, and every point in its interior is in the subtree.
  struct Cell {
    Eigen::Vector3d lo, hi;
  };

  int Build(std::vector<int>* order, int begin, int end, int leaf_size, int parent,
            const Eigen::Vector3d& cell_lo, const Eigen::Vector3d& cell_hi);
  // `rd` is the squared distance from q to the node's cell, accumulated from the per-axis
  // offsets in `off` (Arya & Mount's incremental distance): a tighter prune than the distance
  // to the last splitting plane alone.
  void SearchNearest(int node, const Eigen::Vector3d& q, double rd, Eigen::Vector3d* off,
                     double* best_sq, int* best) const;
  void SearchK(int node, const Eigen::Vector3d& q, double rd, Eigen::Vector3d* off, int k,
               double bound, int* count, int* idx, double* dist) const;

  std::vector<Node> nodes_;
  std::vector<Cell> cells_;  // per node
  std::vector<int> parent_;  // per node; −1 for the root
  void SearchRadius(int node, const Eigen::Vector3d& q, double rd, Eigen::Vector3d* off,
                    double max_sq, std::vector<int>* out) const;

  std::vector<int> leaf_of_;             // position → its leaf node
  std::vector<int> leaf_begin_;          // leaf → its first position, then size()
  int graph_k_ = 0;                      // SetNeighbours' k, 0 before
  std::vector<int> graph_;               // k neighbours per position
  std::vector<double> quarter_kth_;      // position → ¼ of its k-th squared distance
  std::vector<Eigen::Vector3d> points_;  // in leaf order
  std::vector<int> original_index_;      // leaf order → caller's index
};

}  // namespace hm
