// Incremental voxel-hash map for point-to-plane residuals (the role of FAST-LIO2's ikd-tree;
// the hash layout follows KISS-ICP: a few points per voxel; a query visits the voxels
// that its search ball overlaps). Memory is bounded by dropping voxels far from the sensor.
// Every point keeps the direction it was seen from: the two faces of a thin wall are a few
// centimetres apart, and a plane may only be matched from the side it was seen from.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace hm::coarse {

struct VoxelKey {
  int32_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    // Teschner et al. spatial hash primes.
    return (static_cast<size_t>(static_cast<uint32_t>(k.x)) * 73856093u) ^
           (static_cast<size_t>(static_cast<uint32_t>(k.y)) * 19349669u) ^
           (static_cast<size_t>(static_cast<uint32_t>(k.z)) * 83492791u);
  }
};

VoxelKey KeyOf(const Eigen::Vector3d& p, double voxel);

struct MapPoint {
  Eigen::Vector3d p;     // map frame [m]
  Eigen::Vector3f view;  // unit vector from the point towards the sensor that measured it
};

class VoxelMap {
 public:
  // voxel [m], max points per voxel, min spacing between kept points [m].
  VoxelMap(double voxel, int max_points, double min_spacing);

  // Adds points (map frame) measured from `sensor` (map frame) in order; a voxel that is full,
  // or a point closer than the min spacing to a kept one, skips the point. Returns how many
  // were kept.
  size_t Insert(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& sensor);
  // Drops every voxel whose centre is farther than max_distance from `center` [m].
  void RemoveFar(const Eigen::Vector3d& center, double max_distance);
  // Up to k nearest kept points within max_dist of q, nearest first (ties broken by
  // coordinates so that the result does not depend on hash order). Returns the count.
  // The pointers stay valid until the map is next modified.
  int Nearest(const Eigen::Vector3d& q, int k, double max_dist,
              std::vector<const MapPoint*>* out) const;

  size_t voxels() const { return map_.size(); }
  size_t points() const { return points_; }
  bool empty() const { return points_ == 0; }

 private:
  double voxel_;
  size_t max_points_;
  double min_spacing2_;
  size_t points_ = 0;
  std::unordered_map<VoxelKey, std::vector<MapPoint>, VoxelKeyHash> map_;
};

// Voxel-grid downsampling that keeps, per voxel, the point nearest the centroid of the
// voxel's points (not the one nearest the voxel centre, which selects on the noise along a
// surface's normal); returns the kept indices in input order (deterministic).
std::vector<size_t> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double voxel);

}  // namespace hm::coarse
