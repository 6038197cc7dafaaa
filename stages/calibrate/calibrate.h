// calibrate: targetless co-calibration of the ring camera's intrinsics and camera_from_lidar
// (Miao et al., RA-L 2023, section III-A). Camera edges Q from the exposure-fused image,
// LiDAR edge points P from the stitched station cloud, and Levenberg–Marquardt over rounds of
// decreasing bandwidth that maximizes the kernel density of Q at Π(P), eq. (6)–(9).
#pragma once

#include <string>
#include <vector>

#include "stages/common/stage.h"

namespace hm::calibrate {

struct CalibrateOptions : StageOptions {
  // Exposure fusion (Mertens): weights by the bracket's channel count.
  double fusion_contrast_weight;       // ωc [-]
  double fusion_saturation_weight;     // ωs of colour brackets (grey: 0) [-]
  double fusion_exposure_weight;       // ωe of colour brackets [-]
  double fusion_grey_exposure_weight;  // ωe of grey brackets [-]
  // Camera edges.
  std::string canny_thresholds;  // gradient (from the image's statistics) | fixed
  double canny_high_per_median;  // gradient: high = this · median Sobel magnitude [-]
  double canny_high_min;         // gradient: high ≥ this [Sobel magnitude, DN/px]
  double canny_low_ratio;        // gradient: low = this · high [-]
  double canny_low;              // fixed: Canny hysteresis low threshold [Sobel magnitude, DN/px]
  double canny_high;             // fixed: Canny hysteresis high threshold [Sobel magnitude, DN/px]
  double image_blur_px;          // Gaussian σ applied before Canny [px]; 0 = none
  double ring_margin_px;  // edges closer than this to the ring mask's border are dropped [px]
  bool subpixel_edges;    // refine camera edge pixels to sub-pixel positions [-]
  // LiDAR stitching (GICP initialized by the gimbal angles).
  double stitch_voxel_m;                // voxel size of the clouds GICP aligns [m]
  double stitch_max_correspondence_m;   // GICP correspondence distance [m]
  int stitch_max_iterations;            // GICP iterations per gimbal state [-]
  int stitch_num_neighbors;             // neighbours of each point's GICP covariance [-]
  double stitch_covariance_epsilon;     // GICP plane regularization [-]
  double stitch_rotation_epsilon_rad;   // GICP convergence: step rotation below this [rad]
  double stitch_translation_epsilon_m;  // ... and step translation below this [m]
  int stitch_min_inliers;               // fewer GICP pairs: the state did not converge [-]
  // LiDAR edges (azimuth/elevation image).
  int panorama_rows;           // elevation bins over [−90°, 90°] [px]
  int panorama_cols;           // azimuth bins over [−180°, 180°) [px]
  double depth_tolerance;      // a point joins its pixel if range ≤ nearest·(1 + this) [-]
  double min_range_m;          // points closer than this are ignored [m]
  double panorama_smooth_px;   // σ of the normalized convolution that fills holes [px]
  double lidar_canny_low;      // Canny low threshold on the reflectivity image [0–255]
  double lidar_canny_high;     // Canny high threshold [0–255]
  double edge_voxel_m;         // uniform 3-D sampling of edge points: one per voxel [m]
  int max_edge_points;         // cap on P after sampling (evenly thinned) [-]
  int occlusion_window_px;     // edge pixels with a nearer surface this close are dropped [px]
  double occlusion_tolerance;  // relative range step that counts as nearer [-]
  // Model and solve.
  int poly_degree;                     // n of r(θ) = a0 + … + an θⁿ, eq. (4) [-]
  std::vector<double> bandwidths_px;   // KDE bandwidth per round, decreasing [px at ref rows]
  int bandwidth_reference_rows;        // bandwidths scale by image rows / this; 0 = as given [px]
  double min_bandwidth_px;             // scaled bandwidths are not taken below this [px]
  std::string kernel;                  // gaussian | epanechnikov, eq. (7)–(8)
  double kde_grid_step_per_bandwidth;  // coarse KDE grid step = floor(this·h), ≥ 1 [px/px]
  double kde_saturation;    // residual exp(−f/(this·single-edge density)); 0 = 1 − f/f_max [-]
  std::string robust_loss;  // cauchy | huber | none
  double robust_scale;      // scale of the robust loss on residual 1 − f̂ [-]
  int max_iterations;       // LM iterations per round [-]
  int intrinsics_from_round;    // rounds before this index hold intrinsics fixed [-]
  double bound_centre_px;       // |u0 − u0⁰|, |v0 − v0⁰| ≤ this [px]
  std::vector<double> bound_a;  // |ai − ai⁰| ≤ bound_a[i] [px/radⁱ at ref rows]; ≥ n+1
  double bound_affine;          // |c − c⁰|, |d − d⁰|, |e − e⁰| ≤ this [-]
  double bound_translation_m;   // |t − t⁰| per axis ≤ this [m]
  double bound_rotation_deg;    // angle(R, R⁰) ≤ this [deg]; checked after each round
  // Acceptance of the inputs and the result.
  int min_camera_edges;           // fewer camera edge pixels fail [-]
  int min_lidar_edges;            // fewer LiDAR edge points fail [-]
  double min_overlap;             // share of P that must project into the ring initially [-]
  double trim_fraction;           // share of largest distances dropped in eq. (10) [-]
  int refine_iterations;          // point-to-edge refinements after the KDE rounds [-]
  double refine_gate_bandwidths;  // association gate, × the last round's bandwidth [-]
  double refine_huber_px;         // Huber scale of the point-to-edge distance [px]
  bool all_states;                // every gimbal state with images joins the solve as a view [-]
  double visibility_cell_deg;     // camera-view depth buffer cell; 0 = no visibility test [deg]
  double visibility_tolerance;    // hidden when range > the cell's nearest·(1 + this) [-]
  // Where the intrinsics are supported (coverage.h).
  int coverage_bands;        // bands of θ over the ring [-]
  int coverage_sectors;      // azimuth sectors [-]
  int coverage_min_points;   // projected LiDAR edge points that make a cell covered [-]
  double min_ring_coverage;  // a covered share of the ring's area below this warns [-]
  // Diagnostics.
  std::vector<double> curve_bandwidths_px;  // cost-vs-parameter curve bandwidths [px at ref rows]
  int curve_steps;                          // samples per curve (odd) [-]
  double curve_rotation_deg;                // curves span ± this for rx, ry, rz [deg]
  double curve_translation_m;               // curves span ± this for tx, ty, tz [m]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

// The stage definition for the command table.
const StageDef& CalibrateStage();

}  // namespace hm::calibrate
