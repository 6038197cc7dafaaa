// What coarse writes besides the trajectory: the voxel-downsampled coarse map (first point
// per voxel, with its intensity and frame index) and a top-view SVG of map and trajectory.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/point_cloud.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "stages/coarse/flat_index.h"
#include "stages/coarse/odometry.h"
#include "stages/coarse/voxel_map.h"
#include "stages/common/stage.h"

namespace hm::coarse {

class OutputMap {
 public:
  explicit OutputMap(double voxel);
  // Keeps the first point that falls into each voxel, in the order given (deterministic:
  // frames in order, points in frame order).
  void Add(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
           int frame_index);
  size_t size() const { return xyz_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return xyz_; }
  // Fields intensity (float32) and frame (int32, index into trajectory.tum).
  formats::PointCloud ToCloud() const;

 private:
  // Occupancy of 16³ voxels (one bit each). A frame's points come in scan lines, so
  // consecutive points mostly fall into the same block: one hash look-up per block change
  // instead of one per point into a table of a million voxels.
  static constexpr int kBlockBits = 4;  // 16 voxels per block edge
  using Block = std::array<uint64_t, (1 << (3 * kBlockBits)) / 64>;
  double voxel_;
  // Packed block key (PackKey of the block indices) → index into blocks_.
  FlatIndex block_index_;
  std::vector<Block> blocks_;
  std::vector<Eigen::Vector3d> xyz_;
  std::vector<float> intensity_;
  std::vector<int> frame_;
};

// Top view (x right, y up): map cells of `cell` metres shaded by point count, trajectory as
// a polyline with start and end marks, a 10 m scale bar.
std::string TopViewSvg(const std::vector<Eigen::Vector3d>& map_points,
                       const std::vector<Eigen::Vector3d>& trajectory, double cell);

// The adapter's writers (with paths).
// frames.csv's row of frame `frame_id` at trajectory row `index`.
std::vector<std::string> FramesCsvRow(const FrameResult& r, long long frame_id, size_t index);
// W/coarse/: trajectory.tum, map.ply, frames.csv (rows of FramesCsvRow), topview.svg (cells of
// `svg_cell_m` metres), each an output of the manifest.
void WriteOutputs(const std::vector<formats::StampedPose>& traj, const OutputMap& map,
                  const std::vector<std::vector<std::string>>& rows, double svg_cell_m,
                  RunContext& ctx);
// With truth/trajectory.tum: ATE and RPE over `rpe_distance_m` into the manifest's metrics.
void TruthMetrics(const formats::SessionIndex& index, const std::vector<formats::StampedPose>& traj,
                  double rpe_distance_m, RunContext& ctx);

}  // namespace hm::coarse
