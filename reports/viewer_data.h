// What viewer.cpp reads out of W for the 3D view (internal to reports/).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reports/viewer.h"

namespace hm::reports {

// One map of the view: the voxel subset in the map frame and its attributes (empty vectors
// when the attribute is not available).
struct ViewerLayer {
  std::string source;                    // "fine" or "coarse": the map the points come from
  size_t source_points = 0;              // points of that map
  double voxel_m = 0;                    // voxel edge of the subset [m]
  std::vector<Eigen::Vector3d> xyz;      // map frame [m]
  std::vector<std::vector<double>> rgb;  // red, green, blue (0..255) from export
  std::vector<double> colored;           // 1 = colour from the images (export)
  std::vector<double> intensity;         // as in the map
  std::vector<double> tls_mm;            // |point-to-plane distance| to the TLS [mm], −1 = none
  double tls_max_distance_m = 0;         // metrics.max_distance_m: beyond it, outside overlap
  std::string crs_code;                  // "EPSG:…" when export georeferenced the map
  CrsFit crs;                            // map → CRS, when crs_code is set
};

// The exported map (W/export/map.ply, paired point by point with the map export read) or,
// without export, the fine (else coarse) map; an empty layer when there is no map.
ViewerLayer LoadMapLayer(const std::string& work, const ViewerOptions& o,
                         std::vector<std::string>* notes);
// |point-to-plane| distances to W/register/tls_in_map.ply with metrics' own options, or a note.
void AddTlsDistances(const std::string& work, ViewerLayer* layer, std::vector<std::string>* notes);
ViewerLayer LoadCoarseLayer(const std::string& work, const ViewerOptions& o);
// {"stations": [{id, xyz, heading_deg}], "trajectory": [[x, y, z], …]} (map frame).
nlohmann::json LoadStationsAndTrajectory(const std::string& work);

}  // namespace hm::reports
