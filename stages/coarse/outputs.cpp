#include "stages/coarse/outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/ply.h"
#include "stages/coarse/evaluation.h"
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

std::vector<std::string> FramesCsvRow(const FrameResult& r, long long frame_id, size_t index) {
  return {std::to_string(index),
          std::to_string(frame_id),
          formats::FormatFixed(r.stamp, 6),
          std::to_string(r.points_in),
          std::to_string(r.points_used),
          std::to_string(r.matched),
          std::to_string(r.iterations),
          r.converged ? "1" : "0",
          formats::FormatFixed(r.rms_residual_m, 5),
          std::to_string(r.degenerate_dims)};
}

void WriteOutputs(const std::vector<formats::StampedPose>& traj, const OutputMap& map,
                  const std::vector<std::vector<std::string>>& rows, double svg_cell_m,
                  RunContext& ctx) {
  formats::WriteTum(ctx.StagePath("trajectory.tum"), traj);
  formats::WritePly(ctx.StagePath("map.ply"), map.ToCloud());
  formats::WriteCsv(ctx.StagePath("frames.csv"),
                    {"index", "frame_id", "stamp", "points", "points_used", "matched", "iterations",
                     "converged", "rms_residual_m", "degenerate_dims"},
                    rows);
  std::vector<Eigen::Vector3d> path;
  for (const auto& p : traj) path.push_back(p.pose.translation());
  formats::WriteFileAtomic(ctx.StagePath("topview.svg"),
                           TopViewSvg(map.points(), path, svg_cell_m));
  for (const char* f : {"trajectory.tum", "map.ply", "frames.csv", "topview.svg"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
}

void TruthMetrics(const formats::SessionIndex& index, const std::vector<formats::StampedPose>& traj,
                  double rpe_distance_m, RunContext& ctx) {
  const std::string truth_path = index.truth_dir + "/trajectory.tum";
  if (!index.has_truth || !std::filesystem::exists(truth_path)) return;
  const auto truth = formats::ReadTum(truth_path);
  ctx.AddInput(truth_path);
  const TrajectoryErrors e = EvaluateTrajectory(traj, truth, rpe_distance_m);
  auto& m = ctx.metrics();
  m["truth"] = {
      {"matched_poses", e.matched},       {"ate_rmse_m", e.ate_rmse_m},
      {"ate_max_m", e.ate_max_m},         {"ate_unaligned_rmse_m", e.ate_unaligned_rmse_m},
      {"rpe_distance_m", rpe_distance_m}, {"rpe_pairs", e.rpe_pairs},
      {"rpe_trans_pct", e.rpe_trans_pct}, {"rpe_trans_max_pct", e.rpe_trans_max_pct},
      {"rpe_rot_deg", e.rpe_rot_deg},     {"path_length_m", e.path_length_m}};
  // Flat copies of the two headline figures (what the report's checks read).
  m["ate_m"] = e.ate_rmse_m;
  m["rpe_pct"] = e.rpe_trans_pct;
  ctx.log().info("vs truth: ATE {:.4f} m (max {:.4f}), RPE {:.3f} % / {:.0f} m over {:.1f} m",
                 e.ate_rmse_m, e.ate_max_m, e.rpe_trans_pct, rpe_distance_m, e.path_length_m);
}

}  // namespace hm::coarse
