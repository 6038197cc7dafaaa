#include "stages/coarse/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hm::coarse {

VoxelKey KeyOf(const Eigen::Vector3d& p, double voxel) {
  return VoxelKey{static_cast<int32_t>(std::floor(p.x() / voxel)),
                  static_cast<int32_t>(std::floor(p.y() / voxel)),
                  static_cast<int32_t>(std::floor(p.z() / voxel))};
}

VoxelMap::VoxelMap(double voxel, int max_points, double min_spacing)
    : voxel_(voxel),
      max_points_(static_cast<size_t>(std::max(1, max_points))),
      min_spacing2_(min_spacing * min_spacing) {}

size_t VoxelMap::Insert(const std::vector<Eigen::Vector3d>& points) {
  size_t kept = 0;
  for (const auto& p : points) {
    auto& cell = map_[KeyOf(p, voxel_)];
    if (cell.size() >= max_points_) continue;
    bool close = false;
    for (const auto& q : cell) {
      if ((q - p).squaredNorm() < min_spacing2_) {
        close = true;
        break;
      }
    }
    if (close) continue;
    if (cell.empty()) cell.reserve(max_points_);
    cell.push_back(p);
    ++kept;
  }
  points_ += kept;
  return kept;
}

void VoxelMap::RemoveFar(const Eigen::Vector3d& center, double max_distance) {
  const double d2 = max_distance * max_distance;
  for (auto it = map_.begin(); it != map_.end();) {
    const Eigen::Vector3d c((it->first.x + 0.5) * voxel_, (it->first.y + 0.5) * voxel_,
                            (it->first.z + 0.5) * voxel_);
    if ((c - center).squaredNorm() > d2) {
      points_ -= it->second.size();
      it = map_.erase(it);
    } else {
      ++it;
    }
  }
}

int VoxelMap::Nearest(const Eigen::Vector3d& q, int k, double max_dist,
                      std::vector<Eigen::Vector3d>* out) const {
  out->clear();
  if (k <= 0) return 0;
  // (squared distance, point) kept sorted; k is small (≈5), so insertion is cheapest. Equal
  // distances are ordered by coordinates so that hash order never matters.
  struct Cand {
    double d2;
    const Eigen::Vector3d* p;
  };
  auto less = [](const Cand& a, const Cand& b) {
    if (a.d2 != b.d2) return a.d2 < b.d2;
    if (a.p->x() != b.p->x()) return a.p->x() < b.p->x();
    if (a.p->y() != b.p->y()) return a.p->y() < b.p->y();
    return a.p->z() < b.p->z();
  };
  const size_t kk = static_cast<size_t>(k);
  std::vector<Cand> best;
  best.reserve(kk + 1);
  double worst = max_dist * max_dist;  // admission bound: max_dist until k are found
  // Only the voxels that the ball of radius max_dist around q overlaps.
  const VoxelKey lo = KeyOf(q - Eigen::Vector3d::Constant(max_dist), voxel_);
  const VoxelKey hi = KeyOf(q + Eigen::Vector3d::Constant(max_dist), voxel_);
  for (int32_t x = lo.x; x <= hi.x; ++x) {
    for (int32_t y = lo.y; y <= hi.y; ++y) {
      for (int32_t z = lo.z; z <= hi.z; ++z) {
        auto it = map_.find(VoxelKey{x, y, z});
        if (it == map_.end()) continue;
        for (const auto& p : it->second) {
          const double d2 = (p - q).squaredNorm();
          if (d2 > worst) continue;
          const Cand c{d2, &p};
          if (best.size() == kk && !less(c, best.back())) continue;
          best.insert(std::upper_bound(best.begin(), best.end(), c, less), c);
          if (best.size() > kk) best.pop_back();
          if (best.size() == kk) worst = best.back().d2;
        }
      }
    }
  }
  for (const auto& c : best) out->push_back(*c.p);
  return static_cast<int>(out->size());
}

std::vector<size_t> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double voxel) {
  std::unordered_map<VoxelKey, std::pair<size_t, double>, VoxelKeyHash> cells;
  cells.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const VoxelKey k = KeyOf(points[i], voxel);
    const Eigen::Vector3d c((k.x + 0.5) * voxel, (k.y + 0.5) * voxel, (k.z + 0.5) * voxel);
    const double d2 = (points[i] - c).squaredNorm();
    auto [it, inserted] = cells.try_emplace(k, i, d2);
    if (!inserted && d2 < it->second.second) it->second = {i, d2};
  }
  std::vector<size_t> kept;
  kept.reserve(cells.size());
  for (const auto& kv : cells) kept.push_back(kv.second.first);
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace hm::coarse
