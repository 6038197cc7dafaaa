// fine: stationary gimbal scans pre-registered by the gimbal kinematics, refined by GICP pair
// constraints within and across stations and against the coarse map in one pose graph (Ceres),
// re-linearized a few times (docs/fine.md has the formulation). Pure algorithm here: clouds
// and rig in, poses and edge tables out; the adapter (fine_stage.cpp) does the files.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "formats/point_cloud.h"
#include "formats/session.h"
#include "stages/common/gicp.h"
#include "stages/common/stage.h"
#include "stages/fine/denoise.h"

namespace hm::fine {

struct FineOptions : StageOptions {
  GicpOptions gicp;   // the registration core; max_correspondence_distance_m is set per round
  double voxel_m;     // voxel edge of the clouds registered (not of the output map) [m]
  bool oblique_grid;  // that voxel grid oblique to every cloud's axes (ObliqueGrid(), gicp.h)
  std::vector<double> map_correspondence_m;  // schedule of correspondence distances of the
                                             // station-to-coarse-map alignment [m]
  double pair_correspondence_m;  // correspondence distance of the graph's GICP edges [m]
  double map_crop_radius_m;      // coarse-map points farther from a station are ignored [m]
  double max_pair_distance_m;    // scans of two stations farther apart get no edge [m]
  int neighbor_stations;         // a station pairs with its this many nearest stations (0 = all
                                 // within max_pair_distance_m) [count]
  bool inter_all_states;         // across stations, every state pair; false: same state only
  double min_inlier_fraction;    // an edge with fewer inliers / source points is rejected [-]
  double mount_sigma_deg;        // stiffness of the gimbal's fixed transforms, rotation [deg]
  double mount_sigma_m;          // ... and translation [m]
  double level_sigma_deg;        // prior that the standing base is level (roll, pitch) [deg]
  double map_information_scale;  // weight of scan-to-coarse-map edges vs scan pairs [-]
  double outlier_rotation_deg;   // an edge whose residual exceeds this is rejected [deg]
  double outlier_translation_m;  // ... or this [m]
  int max_rejections_per_round;  // outlier edges rejected (one per re-solve) per round [-]
  int refine_rounds;             // re-linearizations (GICP again from the solved poses) [-]
  int max_solver_iterations;     // Ceres iterations per solve [-]
  double roi_margin_m;           // the fine map keeps points this far outside the ROI [m]
  double slice_z_m;              // height of the horizontal slice in the pictures [m]
  double slice_thickness_m;      // thickness of that slice [m]
  DenoiseOptions denoise;        // the fine map's denoising (denoise.h; keys denoise*)

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

// The rig's gimbal (FRAMES.md): base_from_lidar(pitch, yaw).
struct Gimbal {
  Eigen::Isometry3d base_from_yaw = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d yaw_from_pitch = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pitch_from_lidar = Eigen::Isometry3d::Identity();
  double encoder_sigma_deg = 0;  // 1σ of an encoder reading [deg]
};

struct ScanIn {
  int station = 0;                      // index into the station list
  int state = 0;                        // gimbal state id
  double pitch_deg = 0, yaw_deg = 0;    // encoder readings [deg]
  std::vector<Eigen::Vector3d> points;  // lidar frame, already voxel-downsampled [m]
};

struct StationIn {
  std::string id;
  Eigen::Isometry3d map_from_base_prior = Eigen::Isometry3d::Identity();  // station.yaml
};

enum class EdgeKind { kIntra, kInter, kMap };

// One GICP constraint: target_from_source measured between scans (or map ← scan, target -1).
struct Edge {
  EdgeKind kind = EdgeKind::kIntra;
  int target = -1, source = 0;  // scan indices; target -1 is the coarse map
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  // [ω; ρ]
  bool converged = false;
  int num_inliers = 0;
  double fitness = 0;  // mean squared pair distance [m²]
  bool rejected = false;
  std::string reject_reason;
  double residual_deg = 0, residual_m = 0;  // |Log| of the edge after the solve
};

struct FineResult {
  std::vector<Eigen::Isometry3d> map_from_lidar;       // per scan, final
  std::vector<Eigen::Isometry3d> map_from_lidar_init;  // per scan, from gimbal + prior
  std::vector<Eigen::Isometry3d> map_from_base;        // per station, final
  std::vector<double> pitch_deg, yaw_deg;              // per scan, estimated angles
  std::vector<Edge> edges;                             // the last round's edges
  int rounds = 0;
  bool converged = false;  // every solve converged and no scan was left without an edge
};

// Initial scan pose: prior × gimbal(encoder angles).
Eigen::Isometry3d InitialPose(const Gimbal& g, const StationIn& s, const ScanIn& scan);

// Which stations get scan-pair edges: each with its `neighbors` nearest (by position; the
// relation is made symmetric); neighbors <= 0 links every pair. linked[a][b], a != b.
std::vector<std::vector<char>> StationLinks(const std::vector<Eigen::Isometry3d>& map_from_base,
                                            int neighbors);

// The whole fine registration. `coarse_map` is in the map frame (downsampled). Throws
// DataError when a station cannot be aligned to the coarse map.
FineResult RunFine(const std::vector<StationIn>& stations, const std::vector<ScanIn>& scans,
                   const Gimbal& gimbal, const std::vector<Eigen::Vector3d>& coarse_map,
                   const FineOptions& opt, spdlog::logger* log);

// --- pose graph (graph.cpp; Ceres is kept in the .cpp) ---
struct GraphInput {
  std::vector<Eigen::Isometry3d> scan_poses;     // map_from_lidar, initial values
  std::vector<Eigen::Isometry3d> station_poses;  // map_from_base, initial values
  std::vector<int> scan_station;                 // station index of each scan
  std::vector<double> pitch_rad, yaw_rad;        // encoder readings of each scan [rad]
  std::vector<Edge>* edges = nullptr;            // rejected ones are skipped; residuals filled
};
struct GraphResult {
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  std::vector<double> pitch_rad, yaw_rad;  // estimated angles
};
// Solves for scan poses, station poses and angle corrections in place.
GraphResult SolveGraph(GraphInput* in, const Gimbal& g, const FineOptions& opt);

// --- the output maps (maps.cpp) ---
// The fine map: every raw scan point moved by its scan's map_from_lidar, kept inside the ROI
// grown by roi_margin_m (InRoi, stages/common/geometry.h); fields scan_id (index of the scan)
// and intensity (0 where a scan has none).
formats::PointCloud FineMap(const std::vector<formats::PointCloud>& raw_scans,
                            const std::vector<Eigen::Isometry3d>& map_from_lidar,
                            const formats::Roi& roi, double roi_margin_m);
// The merged map: the coarse map outside that ROI, then the fine map; fields intensity and
// source (0 coarse, 1 fine).
formats::PointCloud MergedMap(const formats::PointCloud& coarse, const formats::PointCloud& fine,
                              const formats::Roi& roi, double roi_margin_m);

const StageDef& FineStage();

// The voxel grid of the registered clouds: ObliqueGrid() or the clouds' own axes.
inline Eigen::Matrix3d Grid(const FineOptions& o) {
  return o.oblique_grid ? ObliqueGrid() : Eigen::Matrix3d::Identity();
}

}  // namespace hm::fine
