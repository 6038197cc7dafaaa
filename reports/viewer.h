// The report's interactive 3D view, W/report/viewer.html (issue 25): one self-contained page
// (three.js and Draco's decoder embedded in the binary from reports/viewer/vendor/, the maps
// as Draco inlined as base64, no network request) showing a voxel subset of the colourized map,
// the coarse map on demand, the stations and the trajectory. docs/report.md, "3D view".
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace spdlog {
class logger;
}

namespace hm::reports {

struct ViewerOptions {
  // Bound by ReportOptions (configs/defaults.yaml, report.viewer_*).
  bool enabled;           // write viewer.html [-]
  int max_points;         // points of the map in the view, at most [count]
  int coarse_max_points;  // points of the coarse map in the view, at most [count]
  double voxel_m;         // smallest voxel of the even subset [m]
  double max_error_m;     // Draco position error bound of the view's maps [m]
};

// One point per voxel (the one nearest the voxel's centre), the voxel edge grown from voxel_m
// until at most max_points remain, so the density is even. Returns the kept indices in
// ascending order; `used_voxel_m` gets the edge used.
std::vector<size_t> VoxelSubset(const std::vector<Eigen::Vector3d>& xyz, double voxel_m,
                                size_t max_points, double* used_voxel_m);

// CRS coordinates as a quadratic polynomial of map coordinates, fitted by least squares to
// pairs of one map's points (exact transforms of export): crs = offset + C · m((p − centre) / s),
// m = (1, x, y, z, x², xy, xz, y², yz, z²), s = the larger half-extent of the map (≥ 1 m). Map →
// UTM bends with the Earth (about 0.8 mm at 100 m): a plane fit would not do; what the quadratic
// misses is measured on every pair (max_error_m).
struct CrsFit {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // map frame [m]
  double scale_m = 1;                                // s [m]
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // CRS [m]
  Eigen::Matrix<double, 3, 10> coeffs = Eigen::Matrix<double, 3, 10>::Zero();
  double max_error_m = 0;  // largest |fit − CRS| over the pairs [m]
  Eigen::Vector3d Apply(const Eigen::Vector3d& p_map) const;
};
CrsFit FitCrs(const std::vector<Eigen::Vector3d>& map, const std::vector<Eigen::Vector3d>& crs);

// Writes W/report/viewer.html (and the Draco files it inlines, viewer_map.drc and
// viewer_coarse.drc) from what the stages left in `work_dir`. Returns what the index page says
// of it: {"written": bool, "reason": why not, "points", "voxel_m", "attributes", "notes"}.
// Throws on unreadable inputs (the caller shows the error in the report).
nlohmann::json WriteViewer(const ViewerOptions& o, const std::string& work_dir,
                           const std::string& session_id, spdlog::logger* log);

// The embedded vendor files (reports/viewer/vendor/, cmake/EmbedViewer.cmake) and the viewer's
// own script and style (reports/viewer/viewer.js, viewer.css).
std::string ViewerAsset(const std::string& name);

}  // namespace hm::reports
