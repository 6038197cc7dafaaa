#include "stages/coarse/outputs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "stages/common/cell_raster.h"

namespace hm::coarse {
namespace {

// Floor division by 2^bits, also for negative indices (>> of a negative int is
// implementation-defined before C++20).
int64_t FloorShift(int32_t v, int bits) {
  const int64_t x = v;
  return x >= 0 ? x >> bits : ~((~x) >> bits);
}

}  // namespace

OutputMap::OutputMap(double voxel) : voxel_(voxel) {}

void OutputMap::Add(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
                    int frame_index) {
  const int32_t inner = (1 << kBlockBits) - 1;
  uint64_t last_key = ~uint64_t{0};
  Block* block = nullptr;
  for (size_t i = 0; i < pts.size(); ++i) {
    const VoxelKey k = KeyOf(pts[i], voxel_);
    const int64_t bx = FloorShift(k.x, kBlockBits), by = FloorShift(k.y, kBlockBits),
                  bz = FloorShift(k.z, kBlockBits);
    const uint64_t key = PackKey(bx, by, bz);
    if (key != last_key) {
      const auto [slot, inserted] =
          block_index_.TryEmplace(key, static_cast<uint32_t>(blocks_.size()));
      if (inserted) blocks_.emplace_back().fill(0);
      block = &blocks_[*slot];
      last_key = key;
    }
    const uint32_t bit = static_cast<uint32_t>((k.x & inner) | ((k.y & inner) << kBlockBits) |
                                               ((k.z & inner) << (2 * kBlockBits)));
    uint64_t& word = (*block)[bit >> 6];
    const uint64_t m = uint64_t{1} << (bit & 63);
    if (word & m) continue;
    word |= m;
    xyz_.push_back(pts[i]);
    intensity_.push_back(i < intensity.size() ? intensity[i] : 0.0f);
    frame_.push_back(frame_index);
  }
}

formats::PointCloud OutputMap::ToCloud() const {
  formats::PointCloud c;
  c.xyz = xyz_;
  auto& in = c.AddField("intensity", formats::ScalarType::kFloat32);
  for (size_t i = 0; i < xyz_.size(); ++i) in.values[i] = intensity_[i];
  auto& fr = c.AddField("frame", formats::ScalarType::kInt32);
  for (size_t i = 0; i < xyz_.size(); ++i) fr.values[i] = frame_[i];
  return c;
}

std::string TopViewSvg(const std::vector<Eigen::Vector3d>& map_points,
                       const std::vector<Eigen::Vector3d>& trajectory, double cell) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (const auto& p : map_points) grow(p);
  for (const auto& p : trajectory) grow(p);
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d::Constant(1.0);
  hi += Eigen::Vector2d::Constant(1.0);
  // Scale so that the larger side is ~1600 px.
  const double scale = 1600.0 / std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double w = (hi.x() - lo.x()) * scale, h = (hi.y() - lo.y()) * scale;
  auto X = [&](double x) { return (x - lo.x()) * scale; };
  auto Y = [&](double y) { return (hi.y() - y) * scale; };
  std::map<std::pair<long, long>, int> counts;  // ordered: the file is deterministic
  for (const auto& p : map_points) {
    ++counts[{static_cast<long>(std::floor(p.x() / cell)),
              static_cast<long>(std::floor(p.y() / cell))}];
  }
  int max_count = 1;
  for (const auto& kv : counts) max_count = std::max(max_count, kv.second);
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << " " << h << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  CellRaster raster(lo, hi, cell);
  for (const auto& [key, n] : counts) {
    // Darker where more map points stack up (walls) than on floors seen edge-on.
    const auto shade = uint8_t(200 - static_cast<int>(200.0 * std::sqrt(double(n) / max_count)));
    raster.Paint((double(key.first) + 0.5) * cell, (double(key.second) + 0.5) * cell, shade, shade,
                 shade);
  }
  s << raster.SvgImage(lo.x(), hi.y(), scale);
  if (!trajectory.empty()) {
    s << "<polyline fill=\"none\" stroke=\"red\" stroke-width=\"2\" points=\"";
    for (const auto& p : trajectory) s << X(p.x()) << "," << Y(p.y()) << " ";
    s << "\"/>\n<circle cx=\"" << X(trajectory.front().x()) << "\" cy=\""
      << Y(trajectory.front().y()) << "\" r=\"6\" fill=\"green\"/>\n<circle cx=\""
      << X(trajectory.back().x()) << "\" cy=\"" << Y(trajectory.back().y())
      << "\" r=\"6\" fill=\"blue\"/>\n";
  }
  s << "<line x1=\"20\" y1=\"" << h - 20 << "\" x2=\"" << 20 + 10 * scale << "\" y2=\"" << h - 20
    << "\" stroke=\"black\" stroke-width=\"3\"/>\n<text x=\"20\" y=\"" << h - 28
    << "\" font-size=\"16\" font-family=\"sans-serif\">10 m</text>\n</svg>\n";
  return s.str();
}

}  // namespace hm::coarse
