// Occupancy voxel grid of the coarse map (free space carved along the mobile run's LiDAR rays)
// and the 2D floor grid of cells the robot can stand on, reachable from its trajectory.
// Pure algorithms: no I/O, no config parsing.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

namespace hm::plan {

enum class Voxel : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

struct OccupancyOptions {
  double voxel_m;       // edge of a voxel [m]
  int min_hits;         // map points needed to call a voxel occupied [-]
  double carve_stop_m;  // rays carve free space up to this distance before their point [m]
  double margin_m;      // the grid extends this far beyond the map's bounding box [m]
};

class VoxelGrid {
 public:
  VoxelGrid() = default;
  VoxelGrid(const Eigen::Vector3d& min_corner, const Eigen::Vector3i& dims, double voxel_m);

  double voxel() const { return voxel_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  const Eigen::Vector3d& min_corner() const { return min_; }
  Eigen::Vector3i IndexOf(const Eigen::Vector3d& p) const;
  bool Inside(const Eigen::Vector3i& i) const;
  Eigen::Vector3d Center(const Eigen::Vector3i& i) const;
  // Outside the grid reads as unknown.
  Voxel At(const Eigen::Vector3i& i) const;
  void Set(const Eigen::Vector3i& i, Voxel v);
  // True when an occupied voxel lies on the segment a → b before the last `stop_m` of it
  // (3D DDA, Amanatides & Woo), so that the target surface itself does not occlude.
  bool Blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double stop_m) const;
  // Calls f(index) for each voxel the segment a → (b − stop_m along it) passes, in order; f
  // returns false to stop early.
  template <typename F>
  void Traverse(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double stop_m, F f) const;
  size_t Count(Voxel v) const;

 private:
  size_t Linear(const Eigen::Vector3i& i) const {
    return (size_t(i.z()) * size_t(dims_.y()) + size_t(i.y())) * size_t(dims_.x()) + size_t(i.x());
  }
  Eigen::Vector3d min_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double voxel_ = 1;
  std::vector<Voxel> cells_;
};

// points[k] was measured from sensor origins[k] (both map frame). Occupied voxels hold at least
// min_hits points; every voxel a ray passes before its point is free unless occupied.
VoxelGrid BuildOccupancy(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& origins, const OccupancyOptions& o);

struct FloorOptions {
  double floor_z_m;           // height of the floor (the base frame's z on it) [m]
  double step_height_m;       // obstacles lower than this above the floor are ignored [m]
  double mast_height_m;       // the robot with its mast needs free space up to this height [m]
  double footprint_radius_m;  // the robot's footprint is a disc of this radius [m]
};

// Cells of the voxel grid's xy layout. A cell is traversable when the disc of the footprint
// around it has no occupied voxel between step height and mast height and every column of
// the disc was seen free by some ray; reachable cells are connected (8-neighbourhood) to the
// trajectory through traversable cells or cells the trajectory itself crossed (the robot
// drove there: doors narrower than the footprint test stay passable). A viewpoint needs a
// cell that is both reachable and traversable (StandOn).
struct FloorGrid {
  Eigen::Vector2d min_corner = Eigen::Vector2d::Zero();  // [m]
  double cell_m = 1;                                     // [m]
  int nx = 0, ny = 0;
  double floor_z_m = 0;                         // [m]
  std::vector<uint8_t> traversable, reachable;  // nx*ny, row-major in y
  int seeds = 0;                                // trajectory cells that were traversable
  int blocked_columns = 0;  // columns with an occupied voxel in the robot's height band
  int seen_columns = 0;     // columns with a free voxel in that band
  int traversable_cells = 0;

  int Id(int ix, int iy) const { return iy * nx + ix; }
  bool Valid(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
  // Cell of a map point (-1 when outside).
  int CellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d CenterOf(int id) const;
  bool Reachable(const Eigen::Vector2d& p) const {
    const int c = CellOf(p);
    return c >= 0 && reachable[size_t(c)] != 0;
  }
  // Reachable and traversable: the robot can drive there and stand with its footprint.
  bool StandOn(const Eigen::Vector2d& p) const {
    const int c = CellOf(p);
    return c >= 0 && reachable[size_t(c)] != 0 && traversable[size_t(c)] != 0;
  }
};

FloorGrid BuildFloor(const VoxelGrid& grid, const std::vector<Eigen::Vector3d>& trajectory,
                     const FloorOptions& o);

template <typename F>
void VoxelGrid::Traverse(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double stop_m,
                         F f) const {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  const double t_end = len - stop_m;  // in metres along the segment
  if (t_end <= 0 || len <= 0) return;
  const Eigen::Vector3d u = d / len;
  Eigen::Vector3i i = IndexOf(a);
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = u[k] > 0 ? 1 : (u[k] < 0 ? -1 : 0);
    const double edge = min_[k] + (i[k] + (step[k] > 0 ? 1 : 0)) * voxel_;
    t_max[k] = step[k] != 0 ? (edge - a[k]) / u[k] : 1e300;
    t_delta[k] = step[k] != 0 ? voxel_ / std::abs(u[k]) : 1e300;
  }
  double t = 0;
  while (t <= t_end) {
    if (!f(i)) return;
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    t = t_max[k];
    t_max[k] += t_delta[k];
    i[k] += step[k];
  }
}

}  // namespace hm::plan
