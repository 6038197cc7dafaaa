// FineOptions: every key of the `fine:` section of configs/defaults.yaml (defaults live there).
#include "stages/fine/fine.h"

namespace hm::fine {

void FineOptions::Bind(OptionBinder& b) {
  gicp = GicpOptions{};
  gicp.factor = GicpFactor::kGicp;
  b.Int("gicp_max_iterations", &gicp.max_iterations, "", "Gauss-Newton iterations per GICP", 1,
        1000);
  b.Int("gicp_num_neighbors", &gicp.num_neighbors, "", "Neighbours of each point's covariance", 3,
        100);
  b.Double("gicp_covariance_epsilon", &gicp.covariance_epsilon, "",
           "Plane regularization of the covariances (smallest eigenvalue)", 1e-6, 1);
  b.Double("gicp_rotation_epsilon_rad", &gicp.rotation_epsilon_rad, "rad",
           "GICP converged when the step's rotation is below this", 1e-12, 0.1);
  b.Double("gicp_translation_epsilon_m", &gicp.translation_epsilon_m, "m",
           "... and its translation below this", 1e-12, 0.1);
  b.Double("gicp_damping", &gicp.damping, "", "Levenberg damping on the GICP Hessian", 0, 1e6);
  std::string kernel;
  b.String("gicp_robust_kernel", &kernel, "IRLS kernel of the GICP pairs",
           {"none", "huber", "cauchy"});
  gicp.robust_kernel = kernel == "huber"    ? RobustKernel::kHuber
                       : kernel == "cauchy" ? RobustKernel::kCauchy
                                            : RobustKernel::kNone;
  b.Double("gicp_robust_kernel_width_m", &gicp.robust_kernel_width_m, "m",
           "Scale of the GICP kernel", 0, 10);
  b.Int("gicp_min_inliers", &gicp.min_inliers, "", "Fewer GICP pairs: not converged", 6, 100000000);
  b.Int("num_threads", &gicp.num_threads, "", "Threads of GICP and Ceres", 1, 256);
  b.Double("voxel_m", &voxel_m, "m", "Voxel edge of the clouds registered", 0.005, 1);
  b.Bool("oblique_grid", &oblique_grid,
         "That voxel grid oblique to the clouds' axes: a grid parallel to noisy walls, floors "
         "and ceilings shifts each towards its voxels' middles (docs/register.md)");
  b.Doubles("map_correspondence_m", &map_correspondence_m, "m",
            "Shrinking correspondence distances of the pre-registration", 1, 10, 0.01, 10);
  b.Double("pair_correspondence_m", &pair_correspondence_m, "m",
           "Correspondence distance of the pose-graph edges", 0.005, 2);
  // GicpCloud checks the whole struct; each alignment then sets its own distance.
  gicp.max_correspondence_distance_m = pair_correspondence_m;
  b.Double("map_crop_radius_m", &map_crop_radius_m, "m",
           "Coarse-map points farther from a station are ignored", 1, 1000);
  b.Double("max_pair_distance_m", &max_pair_distance_m, "m",
           "Scans of different stations farther apart get no edge", 0, 1000);
  b.Int("neighbor_stations", &neighbor_stations, "",
        "Each station gets scan-pair edges with its this many nearest stations (0 = all)", 0, 1000);
  b.Bool("inter_all_states", &inter_all_states,
         "Across stations, an edge for every pair of states; false: only between equal states");
  b.Double("min_inlier_fraction", &min_inlier_fraction, "",
           "Edges with fewer inliers per source point are rejected", 0, 1);
  b.Double("mount_sigma_deg", &mount_sigma_deg, "deg", "Gimbal mount stiffness, rotation", 1e-6,
           10);
  b.Double("mount_sigma_m", &mount_sigma_m, "m", "Gimbal mount stiffness, translation", 1e-7, 1);
  b.Double("level_sigma_deg", &level_sigma_deg, "deg", "Prior that the standing base is level",
           1e-6, 90);
  b.Double("map_information_scale", &map_information_scale, "",
           "Weight of scan-to-coarse-map edges relative to scan pairs", 1e-9, 1e3);
  b.Double("outlier_rotation_deg", &outlier_rotation_deg, "deg",
           "Edges with a larger rotation residual after the solve are rejected", 1e-6, 180);
  b.Double("outlier_translation_m", &outlier_translation_m, "m",
           "Edges with a larger translation residual after the solve are rejected", 1e-7, 100);
  b.Int("max_rejections_per_round", &max_rejections_per_round, "",
        "Outlier edges rejected per round (one per re-solve)", 0, 1000);
  b.Int("refine_rounds", &refine_rounds, "", "Re-linearizations after the first graph solve", 0,
        20);
  b.Int("max_solver_iterations", &max_solver_iterations, "", "Ceres iterations per solve", 1,
        10000);
  b.Double(
      "roi_margin_m", &roi_margin_m, "m",
      "The fine map keeps points up to this far outside the ROI (noise tails of boundary walls)", 0,
      10);
  b.Double("slice_z_m", &slice_z_m, "m", "Height (map z) of the slice drawn in the pictures", -1000,
           1000);
  b.Double("slice_thickness_m", &slice_thickness_m, "m", "Thickness of that slice", 0.001, 10);
  DenoiseOptions& d = denoise;  // denoise.h has what each does
  b.Bool("denoise", &d.enabled, "Project the fine map onto local planes (false: raw returns)");
  b.Double("denoise_range_sigma_0_m", &d.range_sigma_0_m, "m", "Range noise 1 sigma at 0 m", 0, 1);
  b.Double("denoise_range_sigma_per_m", &d.range_sigma_per_m, "m/m", "Its growth per m", 0, 1);
  b.Double("denoise_voxel_m", &d.voxel_m, "m", "One fit per voxel of this edge", 0.001, 1);
  b.Double("denoise_radius_sigmas", &d.radius_sigmas, "", "Fit radius in sigmas", 0.1, 100);
  b.Double("denoise_min_radius_m", &d.min_radius_m, "m", "Fit radius at least", 0.001, 1);
  b.Double("denoise_max_radius_m", &d.max_radius_m, "m", "Fit radius at most", 0.001, 1);
  b.Double("denoise_inlier_sigmas", &d.inlier_sigmas, "", "Inlier band in sigmas", 0.1, 10);
  b.Double("denoise_max_shift_sigmas", &d.max_shift_sigmas, "", "Move band in sigmas", 0.1, 10);
  b.Double("denoise_max_rms_sigmas", &d.max_rms_sigmas, "", "One surface: RMS <= this", 0.1, 10);
  b.Int("denoise_min_points", &d.min_points, "", "Inliers a plane needs", 3, 100000);
  b.Int("denoise_max_fit_points", &d.max_fit_points, "", "Points per fit at most", 3, 1000000);
  b.Int("denoise_ransac_trials", &d.ransac_trials, "", "RANSAC hypotheses per plane", 1, 10000);
  b.Bool("denoise_write_raw", &d.write_raw, "Also write the raw returns, W/fine/map_raw.ply");
  d.num_threads = gicp.num_threads;
}

bool FineOptions::Check(std::string* why) const {
  if (!CheckDenoise(denoise, why)) return false;
  std::string g;
  if (!gicp.Check(&g)) {
    *why = "gicp: " + g;
    return false;
  }
  if (gicp.robust_kernel != RobustKernel::kNone && gicp.robust_kernel_width_m <= 0) {
    *why = "gicp_robust_kernel_width_m must be > 0 with a robust kernel";
    return false;
  }
  for (size_t i = 1; i < map_correspondence_m.size(); ++i) {
    if (map_correspondence_m[i] > map_correspondence_m[i - 1]) {
      *why = "map_correspondence_m must not increase";
      return false;
    }
  }
  if (pair_correspondence_m > map_correspondence_m.back()) {
    *why = "pair_correspondence_m must not exceed the last map_correspondence_m";
    return false;
  }
  return true;
}

}  // namespace hm::fine
