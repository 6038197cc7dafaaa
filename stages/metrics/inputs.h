// What the metrics stage reads from the work dir:
//   W/ingest/index.json, session.yaml   the truth folder; the ROI (coarse_roi crop)
//   W/coarse/map.ply, W/fine/map.ply    the maps (or metrics.coarse_map_path, fine_map_path)
//   W/register/tls_in_map.ply           the registered TLS (optional: accuracy vs TLS)
//   <truth>/scene.ply                   the true mesh, in simulation (read once)
//   W/calibrate/manifest.json           calibrate's projection error (optional)
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stages/common/stage.h"
#include "stages/metrics/metrics.h"

namespace hm::metrics {

struct MetricsMap {
  std::string name;  // coarse | coarse_roi | fine
  std::string path;  // the file it came from
  Points points;     // map frame [m]
};

struct MetricsInputs {
  std::vector<MetricsMap> maps;  // in this order: coarse, coarse_roi, fine (those present)
  Points tls;                    // registered TLS in the map frame; empty when absent
  bool has_mesh = false;         // the session's truth has scene.ply
  Points mesh_vertices;          // [m]
  std::vector<Eigen::Vector3i> mesh_faces;
  nlohmann::json projection_error_px;  // calibrate's figure; null when absent
};

// Reads every input, registering each with ctx.AddInput; the coarse_roi map is the coarse map
// inside the session's ROI grown by o.roi_margin_m (InRoi). Throws DataError naming the file
// when a configured map is missing or no map exists.
MetricsInputs ReadMetricsInputs(RunContext& ctx, const MetricsOptions& o);

}  // namespace hm::metrics
