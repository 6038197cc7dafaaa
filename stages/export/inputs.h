// What the export stage reads from the work dir, and the views it derives:
//   W/ingest/index.json, session.yaml   images, stations, gimbal, georeference (required)
//   W/calibrate/calibration.yaml        camera_from_lidar, intrinsics (required)
//   W/coarse/trajectory.tum, map.ply    map_from_base per frame; the coarse map with fields
//                                       intensity and frame (row of trajectory.tum) (required)
//   W/fine/stations.yaml                map_from_lidar per station state (optional)
//   W/fine/map.ply                      the fine map, field scan_id = index of the state in
//                                       stations.yaml order, optional intensity (optional;
//                                       exported instead of the coarse map when present)
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "formats/calibration.h"
#include "formats/session.h"
#include "stages/common/stage.h"
#include "stages/export/colorize.h"

namespace hm::exporter {

struct ExportOptions;

// One image (or one bracket of a station state) with its pose and time window.
struct ViewSpec {
  ColorView view;
  std::vector<std::string> paths;  // one image, or a bracket to fuse
  std::vector<double> exposure_us;
  std::string label;  // for logs: "mobile 12.00 s", "station S01 state 3"
};

struct ExportInputs {
  std::vector<Eigen::Vector3d> xyz;  // map frame [m]
  std::vector<double> time;          // capture time, session clock [s]
  std::vector<uint32_t> scan_id;     // coarse: frame (trajectory row); fine: state index
  std::vector<float> intensity;
  std::string map_source;  // "coarse" or "fine"
  // Fine map: each scan_id's station state ("S01 state 2") and map_from_lidar; empty for coarse.
  std::vector<std::pair<std::string, Eigen::Isometry3d>> scan_poses;
  formats::Calibration cal;
  formats::SessionMeta meta;
  std::vector<ViewSpec> views;
  int images_outside_trajectory = 0;  // mobile images without a pose (skipped)
};

// Reads every input, registering each with ctx.AddInput. Throws DataError naming the missing
// or bad file.
ExportInputs ReadExportInputs(RunContext& ctx, const ExportOptions& o);

// One view's image: a single image, or a bracket merged as `o.bracket_fusion` says (images.h).
// Throws std::runtime_error naming the file when an image cannot be read.
RgbImage LoadView(const ViewSpec& v, const ExportOptions& o);

// The map coloured from every view (views.cpp) when o.colorize, else every point uncoloured.
// Throws DataError naming the view and its image when an image cannot be read.
ColorizeResult ColorizeViews(const ExportInputs& in, const ExportOptions& o, spdlog::logger* log);

}  // namespace hm::exporter
