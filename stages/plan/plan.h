// plan: stationary viewpoints for the region of interest, from the coarse map (issue 7).
// Reads W/coarse/map.ply + trajectory.tum and W/ingest/session.yaml (ROI, gimbal); writes
// W/plan/viewpoints.yaml (what `hybridmap simulate --stations` reads), coverage.json and
// plan.svg. See docs/plan.md.
#pragma once

#include <string>
#include <vector>

#include "stages/common/stage.h"
#include "stages/plan/planner.h"

namespace hm::plan {

struct PlanOptions : StageOptions {
  // Occupancy and floor.
  double voxel_m;             // occupancy voxel edge [m]
  int min_hits;               // map points that make a voxel occupied [-]
  double carve_stop_m;        // free space is carved up to this distance before a point [m]
  double step_height_m;       // obstacles lower than this above the floor are ignored [m]
  double mast_height_m;       // the robot needs free space up to this height [m]
  double footprint_radius_m;  // radius of the robot's footprint disc [m]
  // ROI.
  std::vector<double> roi_polygon;  // x0, y0, x1, y1, ... map frame; empty = session.yaml [m]
  std::vector<double> roi_z;        // [z_min, z_max]; empty = session.yaml [m]
  double sample_spacing_m;          // ROI surface sampling cell [m]
  int sample_min_points;            // map points a sample cell needs [-]
  double normal_radius_m;           // neighbourhood of the normal fit [m]
  // Scanner.
  double range_min_m;                // [m]
  double range_max_m;                // usable range [m]
  double blind_cone_half_angle_deg;  // unseen cone about straight down [deg]
  double max_incidence_deg;          // [deg]
  double angular_step_deg;           // point spacing of a stationary scan in angle [deg]
  double max_point_spacing_m;        // required spacing on the surface [m]
  double occlusion_margin_m;         // see ScannerModel [m]
  // Selection and candidates.
  double candidate_spacing_m;  // [m]
  double candidate_margin_m;   // [m]
  double target_coverage;      // [0..1]
  double min_gain_share;       // [0..1]
  double min_overlap;          // [0..1]
  int max_viewpoints;          // [-]
  int improvement_rounds;      // [-]
  int max_grid_step;           // baseline grids tried, in candidate cells [-]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
  // The core's options; scan_centre_height_m comes from the gimbal (session.yaml).
  PlannerOptions ToPlanner(double scan_centre_height_m) const;
};

// The top-view SVG: coarse map density, reachable floor, ROI outline, samples coloured by how
// many planned scans cover them, the route and the numbered viewpoints.
std::string PlanSvg(const PlanInput& in, const PlanResult& r);

const StageDef& PlanStage();

}  // namespace hm::plan
