#include "stages/coarse/outputs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace hm::coarse {

OutputMap::OutputMap(double voxel) : voxel_(voxel) { index_.reserve(size_t{1} << 20); }

void OutputMap::Add(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
                    int frame_index) {
  const int64_t offset = int64_t{1} << 20, mask = (int64_t{1} << 21) - 1;
  // The frame's voxels first (sorted, first point of each), then one map look-up per voxel:
  // far cheaper than a hash look-up per point, same result.
  std::vector<std::pair<uint64_t, uint32_t>> keys(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const VoxelKey k = KeyOf(pts[i], voxel_);
    keys[i] = {static_cast<uint64_t>(((k.x + offset) & mask) | (((k.y + offset) & mask) << 21) |
                                     (((k.z + offset) & mask) << 42)),
               static_cast<uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  for (size_t j = 0; j < keys.size(); ++j) {
    if (j > 0 && keys[j].first == keys[j - 1].first) continue;
    const size_t i = keys[j].second;
    auto [it, inserted] = index_.try_emplace(keys[j].first, static_cast<uint32_t>(xyz_.size()));
    if (!inserted) continue;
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
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<g stroke=\"none\">\n";
  const double cs = std::max(0.5, cell * scale);
  for (const auto& [key, n] : counts) {
    // Darker where more map points stack up (walls) than on floors seen edge-on.
    const int shade = 200 - static_cast<int>(200.0 * std::sqrt(double(n) / max_count));
    s << "<rect x=\"" << X(key.first * cell) << "\" y=\"" << Y((key.second + 1) * cell)
      << "\" width=\"" << cs << "\" height=\"" << cs << "\" fill=\"rgb(" << shade << "," << shade
      << "," << shade << ")\"/>\n";
  }
  s << "</g>\n";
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
