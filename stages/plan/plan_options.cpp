// PlanOptions: binding to the `plan:` section of the config (defaults in configs/defaults.yaml).
#include "stages/plan/plan.h"

namespace hm::plan {

void PlanOptions::Bind(OptionBinder& b) {
  b.Double("voxel_m", &voxel_m, "m", "Occupancy voxel edge", 0.02, 1);
  b.Int("min_hits", &min_hits, "points", "Coarse-map points that make a voxel occupied", 1, 1000);
  b.Double("carve_stop_m", &carve_stop_m, "m",
           "Rays carve free space up to this distance before their point", 0, 2);
  b.Double("step_height_m", &step_height_m, "m",
           "Obstacles lower than this above the floor are ignored", 0, 1);
  b.Double("mast_height_m", &mast_height_m, "m", "Free space the robot needs above the floor", 0.1,
           5);
  b.Double("footprint_radius_m", &footprint_radius_m, "m", "Radius of the robot's footprint", 0.05,
           3);
  b.Doubles("roi_polygon", &roi_polygon, "m",
            "ROI polygon x0, y0, x1, y1, ... in the map frame; [] = session.yaml's roi");
  b.Doubles("roi_z", &roi_z, "m", "ROI [z_min, z_max]; [] = session.yaml's roi", 0, 2);
  b.Double("sample_spacing_m", &sample_spacing_m, "m", "ROI surface sampling cell", 0.02, 2);
  b.Int("sample_min_points", &sample_min_points, "points",
        "Coarse-map points a sampling cell needs", 1, 10000);
  b.Double("normal_radius_m", &normal_radius_m, "m", "Neighbourhood of the normal fit", 0.02, 2);
  b.Double("range_min_m", &range_min_m, "m", "Nearest usable range of the scanner", 0, 10);
  b.Double("range_max_m", &range_max_m, "m", "Farthest usable range of the scanner", 0.5, 200);
  b.Double("blind_cone_half_angle_deg", &blind_cone_half_angle_deg, "deg",
           "Half angle of the unseen cone about straight down (360x300 deg FoV: 30)", 0, 90);
  b.Double("max_incidence_deg", &max_incidence_deg, "deg",
           "Largest angle between a ray and the surface normal that counts", 1, 89);
  b.Double("angular_step_deg", &angular_step_deg, "deg",
           "Angular spacing of a stationary scan's points", 0.001, 5);
  b.Double("max_point_spacing_m", &max_point_spacing_m, "m",
           "Required point spacing on the surface (range * step / cos incidence)", 0.001, 1);
  b.Double("occlusion_margin_m", &occlusion_margin_m, "m",
           "Occupied voxels within margin / cos(incidence) of a sample do not occlude it", 0, 1);
  b.Double("candidate_spacing_m", &candidate_spacing_m, "m", "Lattice of candidate viewpoints",
           0.05, 10);
  b.Double("candidate_margin_m", &candidate_margin_m, "m",
           "Candidates lie within this distance of the ROI polygon", 0, 100);
  b.Double("target_coverage", &target_coverage, "", "Stop once this share is covered", 0.01, 1);
  b.Double("min_gain_share", &min_gain_share, "",
           "Stop when the best viewpoint adds less than this share", 0, 1);
  b.Double("min_overlap", &min_overlap, "",
           "Each new viewpoint shares at least this with a chosen one (over the smaller scan)", 0,
           1);
  b.Int("max_viewpoints", &max_viewpoints, "", "At most this many viewpoints", 1, 1000);
  b.Int("improvement_rounds", &improvement_rounds, "", "Drop/swap local improvement moves", 0,
        10000);
  b.Int("max_grid_step", &max_grid_step, "cells",
        "Coarsest uniform baseline grid tried, in candidate lattice cells", 1, 100);
}

bool PlanOptions::Check(std::string* why) const {
  if (range_max_m <= range_min_m) {
    *why = "range_max_m must exceed range_min_m";
    return false;
  }
  if (mast_height_m <= step_height_m) {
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
  if (candidate_spacing_m < voxel_m) {
    *why = "candidate_spacing_m must be at least voxel_m";
    return false;
  }
  return true;
}

PlannerOptions PlanOptions::ToPlanner(double scan_centre_height_m) const {
  PlannerOptions p;
  p.occupancy = {voxel_m, min_hits, carve_stop_m, footprint_radius_m + voxel_m};
  p.floor = {0.0, step_height_m, mast_height_m, footprint_radius_m};
  p.surface = {sample_spacing_m, sample_min_points, normal_radius_m};
  p.scanner = {range_min_m,      range_max_m,         blind_cone_half_angle_deg, max_incidence_deg,
               angular_step_deg, max_point_spacing_m, occlusion_margin_m};
  p.selection = {target_coverage, min_gain_share, min_overlap, max_viewpoints, improvement_rounds};
  p.candidate_spacing_m = candidate_spacing_m;
  p.candidate_margin_m = candidate_margin_m;
  p.scan_centre_height_m = scan_centre_height_m;
  p.max_grid_step = max_grid_step;
  return p;
}

}  // namespace hm::plan
