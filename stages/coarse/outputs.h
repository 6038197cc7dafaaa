// What coarse writes besides the trajectory: the voxel-downsampled coarse map (first point
// per voxel, with its intensity and frame index) and a top-view SVG of map and trajectory.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "formats/point_cloud.h"
#include "stages/coarse/voxel_map.h"

namespace hm::coarse {

class OutputMap {
 public:
  explicit OutputMap(double voxel);
  // Keeps the first point that falls into each voxel (deterministic: frames in order).
  void Add(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
           int frame_index);
  size_t size() const { return xyz_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return xyz_; }
  // Fields intensity (float32) and frame (int32, index into trajectory.tum).
  formats::PointCloud ToCloud() const;

 private:
  double voxel_;
  // Voxel key packed into 64 bits (21 bits per axis, ±52 km at 5 cm) → point index.
  std::unordered_map<uint64_t, uint32_t> index_;
  std::vector<Eigen::Vector3d> xyz_;
  std::vector<float> intensity_;
  std::vector<int> frame_;
};

// Top view (x right, y up): map cells of `cell` metres shaded by point count, trajectory as
// a polyline with start and end marks, a 10 m scale bar.
std::string TopViewSvg(const std::vector<Eigen::Vector3d>& map_points,
                       const std::vector<Eigen::Vector3d>& trajectory, double cell);

}  // namespace hm::coarse
