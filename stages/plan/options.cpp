// PlanOptions: binding to the `plan:` section of the config (defaults in configs/defaults.yaml),
// straight into the planner's option structs.
#include "stages/plan/plan.h"

namespace hm::plan {

void PlanOptions::Bind(OptionBinder& b) {
  b.Double("voxel_m", &planner.occupancy.voxel_m, "m", "Occupancy voxel edge", 0.02, 1);
  b.Int("min_hits", &planner.occupancy.min_hits, "points",
        "Coarse-map points that make a voxel occupied", 1, 1000);
  b.Double("carve_stop_m", &planner.occupancy.carve_stop_m, "m",
           "Rays carve free space up to this distance before their point", 0, 2);
  b.Double("step_height_m", &planner.floor.step_height_m, "m",
           "Obstacles lower than this above the floor are ignored", 0, 1);
  b.Double("mast_height_m", &planner.floor.mast_height_m, "m",
           "Free space the robot needs above the floor", 0.1, 5);
  b.Double("footprint_radius_m", &planner.floor.footprint_radius_m, "m",
           "Radius of the robot's footprint", 0.05, 3);
  b.Doubles("roi_polygon", &roi_polygon, "m",
            "ROI polygon x0, y0, x1, y1, ... in the map frame; [] = session.yaml's roi");
  b.Doubles("roi_z", &roi_z, "m", "ROI [z_min, z_max]; [] = session.yaml's roi", 0, 2);
  b.Double("sample_spacing_m", &planner.surface.spacing_m, "m", "ROI surface sampling cell", 0.02,
           2);
  b.Int("sample_min_points", &planner.surface.min_points, "points",
        "Coarse-map points a sampling cell needs", 1, 10000);
  b.Double("normal_radius_m", &planner.surface.normal_radius_m, "m",
           "Neighbourhood of the normal fit", 0.02, 2);
  b.Double("range_min_m", &planner.scanner.range_min_m, "m", "Nearest usable range of the scanner",
           0, 10);
  b.Double("range_max_m", &planner.scanner.range_max_m, "m", "Farthest usable range of the scanner",
           0.5, 200);
  b.Double("blind_cone_half_angle_deg", &planner.scanner.blind_cone_half_angle_deg, "deg",
           "Half angle of the unseen cone about straight down (360x300 deg FoV: 30)", 0, 90);
  b.Double("max_incidence_deg", &planner.scanner.max_incidence_deg, "deg",
           "Largest angle between a ray and the surface normal that counts", 1, 89);
  b.Double("angular_step_deg", &planner.scanner.angular_step_deg, "deg",
           "Angular spacing of a stationary scan's points", 0.001, 5);
  b.Double("max_point_spacing_m", &planner.scanner.max_point_spacing_m, "m",
           "Required point spacing on the surface (range * step / cos incidence)", 0.001, 1);
  b.Double("occlusion_margin_m", &planner.scanner.occlusion_margin_m, "m",
           "Occupied voxels within margin / cos(incidence) of a sample do not occlude it", 0, 1);
  b.Double("candidate_spacing_m", &planner.candidate_spacing_m, "m",
           "Lattice of candidate viewpoints", 0.05, 10);
  b.Double("candidate_margin_m", &planner.candidate_margin_m, "m",
           "Candidates lie within this distance of the ROI polygon", 0, 100);
  b.Double("target_coverage", &planner.selection.target_coverage, "",
           "Stop once this share is covered", 0.01, 1);
  b.Double("min_gain_share", &planner.selection.min_gain_share, "",
           "Stop when the best viewpoint adds less than this share", 0, 1);
  b.Double("min_overlap", &planner.selection.min_overlap, "",
           "Each new viewpoint shares at least this with a chosen one (over the smaller scan)", 0,
           1);
  b.Int("max_viewpoints", &planner.selection.max_viewpoints, "", "At most this many viewpoints", 1,
        1000);
  b.Int("improvement_rounds", &planner.selection.improvement_rounds, "",
        "Drop/swap local improvement moves", 0, 10000);
  b.Int("max_grid_step", &planner.max_grid_step, "cells",
        "Coarsest uniform baseline grid tried, in candidate lattice cells", 1, 100);
}

bool PlanOptions::Check(std::string* why) const {
  const PlannerOptions& p = planner;
  if (p.scanner.range_max_m <= p.scanner.range_min_m) {
    *why = "range_max_m must exceed range_min_m";
    return false;
  }
  if (p.floor.mast_height_m <= p.floor.step_height_m) {
    *why = "mast_height_m must exceed step_height_m";
    return false;
  }
  if (!roi_polygon.empty() && (roi_polygon.size() < 6 || roi_polygon.size() % 2 != 0)) {
    *why = "roi_polygon must hold x, y pairs of at least 3 vertices";
    return false;
  }
  if (!roi_z.empty() && (roi_z.size() != 2 || roi_z[1] <= roi_z[0])) {
    *why = "roi_z must be [z_min, z_max] with z_max > z_min";
    return false;
  }
  if (p.candidate_spacing_m < p.occupancy.voxel_m) {
    *why = "candidate_spacing_m must be at least voxel_m";
    return false;
  }
  return true;
}

}  // namespace hm::plan
