// The whole plan as one pure function of the coarse map: occupancy, reachable floor, ROI
// surface samples, candidate viewpoints, visibility, set cover, drive order, and the uniform
// grid baseline it is compared against. No I/O; the stage adapter (plan_stage.cpp) feeds it.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "stages/plan/occupancy.h"
#include "stages/plan/ordering.h"
#include "stages/plan/selection.h"
#include "stages/plan/surface.h"
#include "stages/plan/visibility.h"

namespace hm::plan {

struct PlannerOptions {
  OccupancyOptions occupancy;  // margin_m is set by Plan(): floor.footprint_radius_m + voxel_m
  FloorOptions floor;          // floor_z_m is set by Plan() from the trajectory
  SurfaceOptions surface;
  ScannerModel scanner;
  SelectionOptions selection;
  double candidate_spacing_m;  // lattice of candidate viewpoints on the floor [m]
  double candidate_margin_m;   // candidates lie within this distance of the ROI polygon [m]
  int max_grid_step;           // coarsest uniform grid tried for the baseline [candidate cells]
};

struct PlanInput {
  std::vector<Eigen::Vector3d> points;      // coarse map [m]
  std::vector<Eigen::Vector3d> origins;     // sensor position that measured each point [m]
  std::vector<Eigen::Vector3d> trajectory;  // base positions of the mobile run [m]
  RoiPrism roi;
  double scan_centre_height_m = 0;  // the stationary scan's centre above the base origin [m]
};

struct PlannedViewpoint {
  Eigen::Vector3d base;     // base origin on the floor, map frame [m]
  double yaw_deg = 0;       // heading of the robot (direction of arrival) [deg]
  int candidate = -1;       // index into PlanResult::candidates
  int covered = 0;          // samples its scan covers [-]
  int gain = 0;             // samples new in driving order [-]
  double cumulative = 0;    // share of samples covered after it (driving order) [0..1]
  double overlap_prev = 0;  // Overlap with the previous viewpoint in driving order [0..1]
  double leg_m = 0;         // floor path from the previous stop (or the start) [m]
};

struct PlanResult {
  VoxelGrid grid;
  FloorGrid floor;
  std::vector<SurfaceSample> samples;
  std::vector<Eigen::Vector3d> candidates;       // base positions [m]
  std::vector<Eigen::Vector2i> candidate_cells;  // lattice indices (grid baseline)
  double candidate_spacing_m = 0;  // the lattice's actual spacing (a whole number of cells) [m]
  std::vector<std::vector<int>> visibility;  // per candidate
  Selection selection;
  Route route;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // the robot at the end of the mobile run
  std::vector<PlannedViewpoint> viewpoints;         // driving order
  std::vector<int> times_covered;                   // per sample, by the plan
  int coverable = 0;                                // samples that any candidate covers
  double coverage = 0;                              // covered / samples [0..1]
  GridPlan grid_baseline;     // the coarsest uniform grid reaching the plan's coverage
  bool grid_reached = false;  // false when no grid step reached it (the densest is reported)
};

// progress(msg) is called at each step. Throws std::invalid_argument for unusable input
// (no points, no reachable floor, no sample, no candidate).
PlanResult Plan(const PlanInput& in, const PlannerOptions& o,
                const std::function<void(const std::string&)>& progress);

}  // namespace hm::plan
