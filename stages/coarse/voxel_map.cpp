#include "stages/coarse/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "stages/coarse/flat_index.h"

namespace hm::coarse {

VoxelKey KeyOf(const Eigen::Vector3d& p, double voxel) {
  const double inv = 1.0 / voxel;  // one division per point instead of three
  return VoxelKey{static_cast<int32_t>(std::floor(p.x() * inv)),
                  static_cast<int32_t>(std::floor(p.y() * inv)),
                  static_cast<int32_t>(std::floor(p.z() * inv))};
}

VoxelMap::VoxelMap(double voxel, int max_points, double min_spacing)
    : voxel_(voxel),
      max_points_(static_cast<size_t>(std::max(1, max_points))),
      min_spacing2_(min_spacing * min_spacing) {}

size_t VoxelMap::Insert(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& sensor) {
  size_t kept = 0;
  for (const auto& p : points) {
    auto& cell = map_[KeyOf(p, voxel_)];
    if (cell.size() >= max_points_) continue;
    bool close = false;
    for (const auto& q : cell) {
      if ((q.p - p).squaredNorm() < min_spacing2_) {
        close = true;
        break;
      }
    }
    if (close) continue;
    if (cell.empty()) cell.reserve(max_points_);
    cell.push_back({p, (sensor - p).normalized().cast<float>()});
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
                      std::vector<const MapPoint*>* out) const {
  out->clear();
  if (k <= 0) return 0;
  // `out` is kept sorted by distance (k is small, ≈5: insertion is cheapest, and no scratch
  // memory is needed). Equal distances are ordered by coordinates so that the hash order, and
  // the order in which voxels are visited, never matter.
  auto less = [&q](const MapPoint* a, double da, const MapPoint* b) {
    const double db = (b->p - q).squaredNorm();
    if (da != db) return da < db;
    if (a->p.x() != b->p.x()) return a->p.x() < b->p.x();
    if (a->p.y() != b->p.y()) return a->p.y() < b->p.y();
    return a->p.z() < b->p.z();
  };
  const size_t kk = static_cast<size_t>(k);
  double worst = max_dist * max_dist;  // admission bound: max_dist until k are found
  auto scan = [&](const std::vector<MapPoint>& cell) {
    for (const MapPoint& p : cell) {
      const double d2 = (p.p - q).squaredNorm();
      if (d2 > worst) continue;
      if (out->size() == kk && !less(&p, d2, out->back())) continue;
      auto pos = out->end();
      while (pos != out->begin() && less(&p, d2, *(pos - 1))) --pos;
      out->insert(pos, &p);
      if (out->size() > kk) out->pop_back();
      if (out->size() == kk) worst = (out->back()->p - q).squaredNorm();
    }
  };
  // The voxel holding q first: its points tighten the bound, so that most of the other
  // voxels the search ball overlaps are skipped by their distance from q.
  const VoxelKey home = KeyOf(q, voxel_);
  if (auto it = map_.find(home); it != map_.end()) scan(it->second);
  const VoxelKey lo = KeyOf(q - Eigen::Vector3d::Constant(max_dist), voxel_);
  const VoxelKey hi = KeyOf(q + Eigen::Vector3d::Constant(max_dist), voxel_);
  // Squared distance from q to the slab [i, i + 1) · voxel along one axis.
  auto gap2 = [this](double c, int32_t i) {
    const double g = std::max({0.0, i * voxel_ - c, c - (i + 1) * voxel_});
    return g * g;
  };
  for (int32_t x = lo.x; x <= hi.x; ++x) {
    const double gx = gap2(q.x(), x);
    for (int32_t y = lo.y; y <= hi.y; ++y) {
      const double gxy = gx + gap2(q.y(), y);
      for (int32_t z = lo.z; z <= hi.z; ++z) {
        if (x == home.x && y == home.y && z == home.z) continue;
        if (gxy + gap2(q.z(), z) > worst) continue;
        auto it = map_.find(VoxelKey{x, y, z});
        if (it != map_.end()) scan(it->second);
      }
    }
  }
  return static_cast<int>(out->size());
}

std::vector<size_t> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double voxel) {
  // Per voxel, the point nearest the centroid of the voxel's points. The point nearest the
  // voxel centre instead selects on the noise along a surface's normal: a ceiling a few
  // centimetres above the centres of its voxels kept, in every voxel, a point whose range
  // noise had moved it down towards the centre, i.e. towards the sensor, while the map (all
  // points) stayed unbiased; the update lifted the robot to close the gap (demo +14 mm in z,
  // the sign following the ceiling's height in the IMU frame modulo scan_voxel_m). The
  // centroid lies on the surface up to the mean noise, and the choice around it is symmetric.
  // The first point of each voxel would be unbiased too, but it is mostly the earliest of
  // the frame, so the kept points would sample the start of each sweep only.
  FlatIndex index(points.size() / 8);
  std::vector<uint32_t> cell_of(points.size());
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (size_t i = 0; i < points.size(); ++i) {
    const VoxelKey k = KeyOf(points[i], voxel);
    const auto [slot, inserted] =
        index.TryEmplace(PackKey(k.x, k.y, k.z), static_cast<uint32_t>(sum.size()));
    if (inserted) {
      sum.push_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    cell_of[i] = *slot;
    sum[*slot] += points[i];
    ++count[*slot];
  }
  for (size_t c = 0; c < sum.size(); ++c) sum[c] /= static_cast<double>(count[c]);  // centroids
  // Nearest to the centroid so far per voxel (the first of equals: deterministic).
  std::vector<std::pair<size_t, double>> best(sum.size(), {0, -1.0});
  for (size_t i = 0; i < points.size(); ++i) {
    const uint32_t c = cell_of[i];
    const double d2 = (points[i] - sum[c]).squaredNorm();
    if (best[c].second < 0 || d2 < best[c].second) best[c] = {i, d2};
  }
  std::vector<size_t> kept;
  kept.reserve(best.size());
  for (const auto& b : best) kept.push_back(b.first);
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace hm::coarse
