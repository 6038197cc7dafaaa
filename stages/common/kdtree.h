// A static 3-D k-d tree for the nearest-neighbour work of GICP: one nearest target point per
// source point every iteration, and k neighbours per point for the covariances. Built once,
// then queried concurrently from many threads (queries are const and allocate nothing).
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
  std::vector<Cell> cells_;              // per node
  std::vector<int> parent_;              // per node; −1 for the root
  std::vector<int> leaf_of_;             // position → its leaf node
  std::vector<Eigen::Vector3d> points_;  // in leaf order
  std::vector<int> original_index_;      // leaf order → caller's index
};

}  // namespace hm
