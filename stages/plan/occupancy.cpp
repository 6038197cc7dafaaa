#include "stages/plan/occupancy.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace hm::plan {

VoxelGrid::VoxelGrid(const Eigen::Vector3d& min_corner, const Eigen::Vector3i& dims, double voxel_m)
    : min_(min_corner), dims_(dims), voxel_(voxel_m) {
  cells_.assign(size_t(dims.x()) * size_t(dims.y()) * size_t(dims.z()), Voxel::kUnknown);
}

Eigen::Vector3i VoxelGrid::IndexOf(const Eigen::Vector3d& p) const {
  return ((p - min_) / voxel_).array().floor().cast<int>();
}

bool VoxelGrid::Inside(const Eigen::Vector3i& i) const {
  return (i.array() >= 0).all() && (i.array() < dims_.array()).all();
}

Eigen::Vector3d VoxelGrid::Center(const Eigen::Vector3i& i) const {
  return min_ + (i.cast<double>().array() + 0.5).matrix() * voxel_;
}

Voxel VoxelGrid::At(const Eigen::Vector3i& i) const {
  return Inside(i) ? cells_[Linear(i)] : Voxel::kUnknown;
}

void VoxelGrid::Set(const Eigen::Vector3i& i, Voxel v) {
  if (Inside(i)) cells_[Linear(i)] = v;
}

bool VoxelGrid::Blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double stop_m) const {
  bool blocked = false;
  Traverse(a, b, stop_m, [&](const Eigen::Vector3i& i) {
    if (!Inside(i)) return true;
    if (cells_[Linear(i)] == Voxel::kOccupied) blocked = true;
    return !blocked;
  });
  return blocked;
}

size_t VoxelGrid::Count(Voxel v) const {
  return size_t(std::count(cells_.begin(), cells_.end(), v));
}

VoxelGrid BuildOccupancy(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& origins, const OccupancyOptions& o) {
  if (points.empty()) throw std::invalid_argument("occupancy: no map points");
  if (points.size() != origins.size()) throw std::invalid_argument("occupancy: origins size");
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (size_t k = 0; k < points.size(); ++k) {
    lo = lo.cwiseMin(points[k]).cwiseMin(origins[k]);
    hi = hi.cwiseMax(points[k]).cwiseMax(origins[k]);
  }
  // Voxel edges on multiples of the voxel size (a level floor at z = 0 lies on an edge).
  lo = ((lo.array() - o.margin_m) / o.voxel_m).floor() * o.voxel_m;
  hi.array() += o.margin_m;
  const Eigen::Vector3i dims = ((hi - lo) / o.voxel_m).array().ceil().cast<int>().max(1);
  VoxelGrid g(lo, dims, o.voxel_m);
  // Hit counts first, then occupancy, then free space along the rays (never over occupied).
  std::vector<uint16_t> hits(size_t(dims.x()) * dims.y() * dims.z(), 0);
  auto lin = [&](const Eigen::Vector3i& i) {
    return (size_t(i.z()) * dims.y() + size_t(i.y())) * dims.x() + size_t(i.x());
  };
  for (const auto& p : points) {
    const Eigen::Vector3i i = g.IndexOf(p);
    if (g.Inside(i) && hits[lin(i)] < 65535) ++hits[lin(i)];
  }
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3i i = g.IndexOf(points[k]);
    if (g.Inside(i) && hits[lin(i)] >= o.min_hits) g.Set(i, Voxel::kOccupied);
  }
  for (size_t k = 0; k < points.size(); ++k) {
    g.Traverse(origins[k], points[k], o.carve_stop_m, [&](const Eigen::Vector3i& i) {
      if (!g.Inside(i)) return true;
      if (g.At(i) == Voxel::kUnknown) g.Set(i, Voxel::kFree);
      return true;
    });
  }
  return g;
}

int FloorGrid::CellOf(const Eigen::Vector2d& p) const {
  const int ix = int(std::floor((p.x() - min_corner.x()) / cell_m));
  const int iy = int(std::floor((p.y() - min_corner.y()) / cell_m));
  return Valid(ix, iy) ? Id(ix, iy) : -1;
}

Eigen::Vector2d FloorGrid::CenterOf(int id) const {
  return min_corner + Eigen::Vector2d(id % nx + 0.5, id / nx + 0.5) * cell_m;
}

FloorGrid BuildFloor(const VoxelGrid& grid, const std::vector<Eigen::Vector3d>& trajectory,
                     const FloorOptions& o) {
  FloorGrid f;
  f.min_corner = grid.min_corner().head<2>();
  f.cell_m = grid.voxel();
  f.nx = grid.dims().x();
  f.ny = grid.dims().y();
  f.floor_z_m = o.floor_z_m;
  const size_t n = size_t(f.nx) * size_t(f.ny);
  // Per column: blocked (an occupied voxel in the robot's height band) and seen (a free voxel).
  std::vector<uint8_t> blocked(n, 0), seen(n, 0);
  // The band: voxels wholly above step height, up to the one holding the mast's top.
  const double zmin = grid.min_corner().z(), vox = grid.voxel();
  const int z0 = std::max(0, int(std::ceil((o.floor_z_m + o.step_height_m - zmin) / vox - 1e-9)));
  const int z1 =
      std::min(grid.dims().z() - 1, int(std::floor((o.floor_z_m + o.mast_height_m - zmin) / vox)));
  for (int iy = 0; iy < f.ny; ++iy) {
    for (int ix = 0; ix < f.nx; ++ix) {
      for (int iz = z0; iz <= z1; ++iz) {
        const Voxel v = grid.At({ix, iy, iz});
        if (v == Voxel::kOccupied) blocked[size_t(f.Id(ix, iy))] = 1;
        if (v == Voxel::kFree) seen[size_t(f.Id(ix, iy))] = 1;
      }
    }
  }
  f.blocked_columns = int(std::count(blocked.begin(), blocked.end(), 1));
  f.seen_columns = int(std::count(seen.begin(), seen.end(), 1));
  // The footprint disc: every column within the radius must be unblocked and seen.
  const int r = int(std::ceil(o.footprint_radius_m / f.cell_m));
  std::vector<Eigen::Vector2i> disc;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (std::hypot(dx, dy) * f.cell_m <= o.footprint_radius_m + 0.5 * f.cell_m) {
        disc.emplace_back(dx, dy);
      }
    }
  }
  f.traversable.assign(n, 0);
  for (int iy = 0; iy < f.ny; ++iy) {
    for (int ix = 0; ix < f.nx; ++ix) {
      bool ok = true;
      for (const auto& d : disc) {
        const int jx = ix + d.x(), jy = iy + d.y();
        if (!f.Valid(jx, jy) || blocked[size_t(f.Id(jx, jy))] || !seen[size_t(f.Id(jx, jy))]) {
          ok = false;
          break;
        }
      }
      f.traversable[size_t(f.Id(ix, iy))] = ok;
      f.traversable_cells += ok;
    }
  }
  // The trajectory's own cells (its segments rasterised at half a cell): the robot drove
  // there, so they connect the floor even where the footprint test is too strict (doors).
  std::vector<uint8_t> on_path(n, 0);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Vector2d b = trajectory[i].head<2>();
    const Eigen::Vector2d a = i > 0 ? Eigen::Vector2d(trajectory[i - 1].head<2>()) : b;
    const int steps = std::max(1, int(std::ceil((b - a).norm() / (0.5 * f.cell_m))));
    for (int k = 0; k <= steps; ++k) {
      const int c = f.CellOf(a + (b - a) * (double(k) / steps));
      if (c >= 0) on_path[size_t(c)] = 1;
    }
  }
  // Breadth-first search from the trajectory over traversable or driven cells.
  f.reachable.assign(n, 0);
  std::deque<int> queue;
  for (size_t c = 0; c < n; ++c) {
    if (!on_path[c]) continue;
    f.reachable[c] = 1;
    ++f.seeds;
    queue.push_back(int(c));
  }
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    const int cx = c % f.nx, cy = c / f.nx;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int jx = cx + dx, jy = cy + dy;
        if (!f.Valid(jx, jy)) continue;
        const size_t j = size_t(f.Id(jx, jy));
        if ((f.traversable[j] || on_path[j]) && !f.reachable[j]) {
          f.reachable[j] = 1;
          queue.push_back(int(j));
        }
      }
    }
  }
  return f;
}

}  // namespace hm::plan
