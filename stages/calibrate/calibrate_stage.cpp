// The calibrate stage adapter: reads W/ingest/ (index, canonical session.yaml) and the
// calibration capture it names, runs the algorithms of core.h / solver.h, writes W/calibrate/.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/pcd.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/yaml_util.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/inputs.h"
#include "stages/calibrate/outputs.h"
#include "stages/calibrate/solver.h"
#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A bandwidth of the config on an image of `rows` rows.
double ScaledBandwidth(const CalibrateOptions& o, double h, int rows) {
  const double k = o.bandwidth_reference_rows > 0 ? double(rows) / o.bandwidth_reference_rows : 1;
  return std::max(o.min_bandwidth_px, h * k);
}

SolveOptions ToSolveOptions(const CalibrateOptions& o, int rows) {
  SolveOptions s;
  for (double h : o.bandwidths_px) s.bandwidths_px.push_back(ScaledBandwidth(o, h, rows));
  s.kernel = KernelFromName(o.kernel);
  s.step_per_bandwidth = o.kde_grid_step_per_bandwidth;
  s.kde_saturation = o.kde_saturation;
  s.robust_loss = o.robust_loss;
  s.robust_scale = o.robust_scale;
  s.max_iterations = o.max_iterations;
  s.poly_degree = o.poly_degree;
  s.bound_centre_px = o.bound_centre_px;
  // r(θ) is in pixels: its bounds scale with the image like the bandwidths. The centre's bound
  // does not (the centre's uncertainty is a mounting tolerance in pixels).
  const double k = o.bandwidth_reference_rows > 0 ? double(rows) / o.bandwidth_reference_rows : 1;
  for (double b : o.bound_a) s.bound_a.push_back(b * k);
  s.intrinsics_from_round = o.intrinsics_from_round;
  s.bound_affine = o.bound_affine;
  s.bound_translation_m = o.bound_translation_m;
  s.bound_rotation_deg = o.bound_rotation_deg;
  s.trim_fraction = o.trim_fraction;
  s.refine_iterations = o.refine_iterations;
  s.refine_gate_bandwidths = o.refine_gate_bandwidths;
  s.refine_huber_px = o.refine_huber_px;
  s.visibility_cell_deg = o.visibility_cell_deg;
  s.visibility_tolerance = o.visibility_tolerance;
  return s;
}

YAML::Node RoundsYaml(const SolveResult& r) {
  YAML::Node rounds(YAML::NodeType::Sequence);
  for (const auto& x : r.rounds) {
    YAML::Node n;
    n["bandwidth_px"] = x.bandwidth_px;
    n["grid_step_px"] = x.grid_step_px;
    n["initial_cost"] = x.initial_cost;
    n["final_cost"] = x.final_cost;
    n["iterations"] = x.iterations;
    n["converged"] = x.converged;
    n["projection_error_px"] = x.projection_error_px;
    rounds.push_back(n);
  }
  return rounds;
}

// Where the result's intrinsics are supported: the ring cells the LiDAR edge points the camera
// sees fall in, over all views; a warning below min_ring_coverage (coverage.h).
RingCoverage Coverage(const std::vector<View>& views, const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3f>& cloud, const formats::Calibration& cal,
                      const CalibrateOptions& opt, RunContext& ctx, std::string* warning) {
  std::vector<Eigen::Isometry3d> lidar_from_ref;
  std::vector<std::vector<char>> visible;
  for (const View& v : views) {
    lidar_from_ref.push_back(v.lidar_from_ref);
    visible.push_back(opt.visibility_cell_deg > 0
                          ? VisibleFromCamera(cloud, points,
                                              cal.camera_from_lidar * v.lidar_from_ref,
                                              opt.visibility_cell_deg, opt.visibility_tolerance)
                          : std::vector<char>());
  }
  const RingCoverage c = ComputeCoverage(
      lidar_from_ref, points, visible, cal,
      CoverageOptions{opt.coverage_bands, opt.coverage_sectors, opt.coverage_min_points});
  nlohmann::json& m = ctx.metrics();
  m["ring_coverage_share"] = c.covered_share;
  m["ring_coverage_elevation_deg"] = {c.elevation_min_deg, c.elevation_max_deg};
  const std::string band =
      std::isnan(c.elevation_min_deg)
          ? std::string("no band")
          : fmt::format("elevation {:.1f}..{:.1f} deg", c.elevation_min_deg, c.elevation_max_deg);
  if (c.covered_share < opt.min_ring_coverage) {
    *warning = fmt::format(
        "LiDAR edge points cover {:.0f} % of the ring ({}; the ring spans {:.1f}..{:.1f} deg), "
        "less than min_ring_coverage {:.0f} %: the intrinsics are extrapolated elsewhere "
        "(calibrate with more gimbal states or a richer scene)",
        100 * c.covered_share, band, 90 - c.theta_max_deg, 90 - c.theta_min_deg,
        100 * opt.min_ring_coverage);
    ctx.log().warn("coverage: {}", *warning);
  } else {
    ctx.log().info("coverage: LiDAR edge points cover {:.0f} % of the ring ({})",
                   100 * c.covered_share, band);
  }
  m["ring_coverage_warning"] = !warning->empty();
  return c;
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& opt = static_cast<const CalibrateOptions&>(base);
  auto& log = ctx.log();
  nlohmann::json& metrics = ctx.metrics();
  const std::string index_path = ctx.WorkPath("ingest/index.json");
  const formats::SessionIndex index = formats::ReadSessionIndex(index_path);
  ctx.AddInput(index_path);
  formats::Diagnostics diag;
  const formats::SessionMeta meta = formats::SessionMetaFromYaml(
      formats::LoadYamlFile(index.session_yaml), index.session_yaml, &diag);
  if (!diag.ok()) throw DataError(diag.problems().front().ToString());
  ctx.AddInput(index.session_yaml);
  const formats::IndexedStation& st = CaptureStation(index, meta, index.session_yaml);

  // Camera edges Q of the calibration capture.
  auto t0 = std::chrono::steady_clock::now();
  const CameraEdgeOptions ceo = CameraEdgeOptionsOf(opt);
  const CameraView ref_view = ReadCameraView(st, meta.calibration.state, meta, opt, ceo, ctx);
  if (ref_view.bracket == 0) {
    throw DataError(index.session_yaml + ": station " + st.id + " has no image of state " +
                    std::to_string(meta.calibration.state) + " (calibration capture)");
  }
  const Image8& fused = ref_view.fused;
  const Image8& cam_edges = ref_view.edge_image;
  const size_t n_q = ref_view.edges.q.size();
  metrics["fusion_s"] = ref_view.fusion_s;
  metrics["camera_edges_s"] = Since(t0) - ref_view.fusion_s;
  metrics["camera_edge_pixels"] = n_q;
  metrics["camera_grey"] = ref_view.grey;
  metrics["camera_bits"] = ref_view.bits;
  metrics["canny_low"] = ref_view.canny.low;
  metrics["canny_high"] = ref_view.canny.high;
  metrics["camera_gradient_median"] = ref_view.canny.median;
  log.info(
      "camera: {} {}-bit {} image(s) fused, Canny {:.1f}/{:.1f} ({}), {} edge pixels in the ring",
      ref_view.bracket, ref_view.bits, ref_view.grey ? "grey" : "colour", ref_view.canny.low,
      ref_view.canny.high,
      ref_view.canny.from_gradient ? fmt::format("{:.2f} x the median gradient {:.1f}",
                                                 opt.canny_high_per_median, ref_view.canny.median)
                                   : std::string("fixed"),
      n_q);
  WritePng(ctx.StagePath("fused.png"), fused);
  WritePng(ctx.StagePath("camera_edges.png"), cam_edges);
  if (int(n_q) < opt.min_camera_edges) {
    throw DataError("too few camera edges: " + std::to_string(n_q) +
                    " edge pixels in the ring (< " + "min_camera_edges " +
                    std::to_string(opt.min_camera_edges) +
                    "); lower canny_low/canny_high or check the images of station " + st.id);
  }

  // LiDAR edges P.
  t0 = std::chrono::steady_clock::now();
  int reference = 0;
  const std::vector<StateCloud> states = ReadStates(st, meta, ctx, &reference);
  StitchOptions sto;
  sto.voxel_m = opt.stitch_voxel_m;
  sto.max_correspondence_m = opt.stitch_max_correspondence_m;
  sto.max_iterations = opt.stitch_max_iterations;
  sto.num_neighbors = opt.stitch_num_neighbors;
  sto.covariance_epsilon = opt.stitch_covariance_epsilon;
  sto.rotation_epsilon_rad = opt.stitch_rotation_epsilon_rad;
  sto.translation_epsilon_m = opt.stitch_translation_epsilon_m;
  sto.min_inliers = opt.stitch_min_inliers;
  const StitchResult stitched = StitchStates(states, reference, sto);
  metrics["stitch_s"] = Since(t0);
  metrics["stitched_points"] = stitched.xyz.size();
  // With simulator truth: each state's stitched pose against the true relative pose.
  const std::vector<double> stitch_truth_deg = StitchTruthDeg(index, st, reference, stitched, ctx);
  nlohmann::json stitch_json = nlohmann::json::array();
  for (size_t i = 0; i < states.size(); ++i) {
    log.info("stitch: state {} moved {:.3f} deg from the gimbal prior (GICP {}){}",
             st.scans[i].state, stitched.correction_deg[i],
             stitched.converged[i] ? "converged" : "did not converge",
             std::isnan(stitch_truth_deg[i])
                 ? std::string()
                 : fmt::format("; {:.3f} deg from the truth", stitch_truth_deg[i]));
    nlohmann::json sj = {{"state", st.scans[i].state},
                         {"correction_deg", stitched.correction_deg[i]},
                         {"converged", bool(stitched.converged[i])}};
    if (!std::isnan(stitch_truth_deg[i])) sj["truth_error_deg"] = stitch_truth_deg[i];
    stitch_json.push_back(sj);
  }
  metrics["stitch"] = stitch_json;
  t0 = std::chrono::steady_clock::now();
  const LidarEdgeOptions leo{opt.panorama_rows,       opt.panorama_cols,      opt.depth_tolerance,
                             opt.min_range_m,         opt.panorama_smooth_px, opt.lidar_canny_low,
                             opt.lidar_canny_high,    opt.edge_voxel_m,       opt.max_edge_points,
                             opt.occlusion_window_px, opt.occlusion_tolerance};
  const LidarEdges le = ExtractLidarEdges(stitched.xyz, stitched.intensity, leo);
  metrics["lidar_edges_s"] = Since(t0);
  metrics["lidar_edge_points"] = le.points.size();
  log.info(
      "lidar: {} points stitched from {} states, {} edge pixels, {} edge points after "
      "sampling",
      stitched.xyz.size(), states.size(), le.edge_pixels, le.points.size());
  WritePng(ctx.StagePath("lidar_reflectivity.png"), le.reflectivity);
  WritePng(ctx.StagePath("lidar_edges.png"), le.edges);
  if (int(le.points.size()) < opt.min_lidar_edges) {
    throw DataError("too few LiDAR edges: " + std::to_string(le.points.size()) +
                    " edge points (< min_lidar_edges " + std::to_string(opt.min_lidar_edges) +
                    "); lower lidar_canny_low/high or check the scans of station " + st.id);
  }

  // Initial guess: session.yaml's rig, r(θ) padded to degree n.
  formats::Calibration initial;
  initial.camera_from_lidar = meta.CameraFromLidarInitial();
  initial.intrinsics = meta.camera.intrinsics;
  initial.image = meta.camera.image;
  if (int(initial.intrinsics.a.size()) > opt.poly_degree + 1) {
    throw DataError(index.session_yaml + ": rig.camera.intrinsics.a has " +
                    std::to_string(initial.intrinsics.a.size()) +
                    " coefficients, more than poly_degree + 1");
  }
  initial.intrinsics.a.resize(size_t(opt.poly_degree + 1), 0.0);
  size_t in_ring = 0;
  for (const auto& p : le.points) {
    Eigen::Vector2d uv;
    in_ring += RingCamera(initial.intrinsics).Project(initial.camera_from_lidar * p, &uv) &&
               InRing(initial.image, initial.intrinsics, uv);
  }
  const double overlap = double(in_ring) / double(le.points.size());
  metrics["initial_overlap"] = overlap;
  if (overlap < opt.min_overlap) {
    throw DataError("too little overlap: " + std::to_string(in_ring) + " of " +
                    std::to_string(le.points.size()) +
                    " LiDAR edge points project into the ring "
                    "at the initial guess (< min_overlap " +
                    std::to_string(opt.min_overlap) + ")");
  }

  // The other gimbal states' images join as more views of the same P, through their stitched
  // poses: the camera rides with the LiDAR, and each view sees other parts of the scene under
  // another tilt, so the biases of any one image's edge set (edges it misses, clutter the LiDAR
  // does not see) average out and the tilt, centre and translation decouple.
  std::vector<CameraView> more;
  if (opt.all_states) {
    t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < st.scans.size(); ++i) {
      if (int(i) == reference) continue;
      CameraView v = ReadCameraView(st, st.scans[i].state, meta, opt, ceo, ctx);
      if (v.bracket == 0) continue;
      v.state = int(i);  // index into the stitched states
      if (int(v.edges.q.size()) < opt.min_camera_edges) {
        log.warn("state {}: {} camera edge pixels (< min_camera_edges), not used",
                 st.scans[i].state, v.edges.q.size());
        continue;
      }
      more.push_back(std::move(v));
    }
    metrics["extra_views_s"] = Since(t0);
  }
  std::vector<View> views{{&ref_view.edges, Eigen::Isometry3d::Identity()}};
  for (const auto& v : more) {
    views.push_back({&v.edges, stitched.ref_from_state[size_t(v.state)].inverse()});
  }
  log.info("solve: {} view(s): the calibration capture (state {}) and {} more state(s)",
           views.size(), meta.calibration.state, more.size());
  const SolveOptions so = ToSolveOptions(opt, initial.image.rows);
  const SolveResult res = Solve(views, le.points, initial, so, &log, &stitched.xyz);
  metrics["views"] = views.size();
  metrics["view_projection_error_px"] = res.view_projection_error_px;
  const formats::Calibration& cal = res.calibration;
  metrics["initial_projection_error_px"] = res.initial_projection_error_px;
  metrics["projection_error_px"] = res.projection_error_px;
  metrics["points_used"] = res.points_used;
  metrics["points_hidden"] = res.points_hidden;
  metrics["converged"] = res.converged;
  metrics["parameters_at_bounds"] = res.at_bounds;
  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& r : res.rounds) {
    rounds.push_back({{"bandwidth_px", r.bandwidth_px},
                      {"kde_s", r.kde_s},
                      {"solve_s", r.solve_s},
                      {"iterations", r.iterations},
                      {"final_cost", r.final_cost},
                      {"projection_error_px", r.projection_error_px}});
  }
  metrics["rounds"] = rounds;
  std::string coverage_warning;
  const RingCoverage coverage =
      Coverage(views, le.points, stitched.xyz, cal, opt, ctx, &coverage_warning);
  YAML::Node extra;
  extra["coverage"] =
      CoverageYaml(coverage, opt.coverage_min_points, opt.min_ring_coverage, coverage_warning);
  extra["rounds"] = RoundsYaml(res);
  extra["initial_projection_error_px"] = res.initial_projection_error_px;
  extra["projection_error_px"] = res.projection_error_px;
  extra["projection_error_definition"] =
      "eq. (10): mean Euclidean distance to the nearest camera edge pixel, largest " +
      formats::FormatDouble(100 * opt.trim_fraction) + " % dropped";
  extra["parameters_at_bounds"] = res.at_bounds;
  extra["lidar_edge_points"] = int(le.points.size());
  extra["camera_edge_pixels"] = int(n_q);
  formats::WriteCalibration(ctx.StagePath("calibration.yaml"), cal, extra);

  WritePng(ctx.StagePath("overlay_before.png"), Overlay(fused, cam_edges, le.points, initial));
  WritePng(ctx.StagePath("overlay_after.png"), Overlay(fused, cam_edges, le.points, cal));
  WritePng(ctx.StagePath("coverage.png"), CoverageImage(fused, coverage, cal));
  std::vector<std::string> outs = {
      "calibration.yaml", "fused.png",          "camera_edges.png",  "lidar_reflectivity.png",
      "lidar_edges.png",  "overlay_before.png", "overlay_after.png", "coverage.png"};
  for (double h_ref : opt.curve_bandwidths_px) {
    const double h = ScaledBandwidth(opt, h_ref, initial.image.rows);
    const KdeGrid grid = BuildKde(ref_view.edges, h, so.kernel, so.step_per_bandwidth);
    const auto curves = CostCurves(grid, le.points, cal, so, opt.curve_steps,
                                   opt.curve_rotation_deg, opt.curve_translation_m);
    const std::string stem = "cost_curves_h" + formats::FormatDouble(h_ref);
    WriteCurves(ctx.StagePath(stem + ".csv"), ctx.StagePath(stem + ".svg"), curves, h);
    outs.push_back(stem + ".csv");
    outs.push_back(stem + ".svg");
  }
  const size_t nb =
      WriteColoredCloud(ctx.StagePath("cloud_before.ply"), stitched.xyz, fused, initial);
  const size_t na = WriteColoredCloud(ctx.StagePath("cloud_after.ply"), stitched.xyz, fused, cal);
  log.info("colorized clouds: {} points before, {} after", nb, na);
  outs.push_back("cloud_before.ply");
  outs.push_back("cloud_after.ply");
  for (const auto& f : outs) ctx.AddOutput(ctx.StagePath(f));

  TruthMetrics(index, cal, initial, coverage, ctx);
  log.info("projection error {:.3f} px -> {:.3f} px over {} points",
           res.initial_projection_error_px, res.projection_error_px, res.points_used);
}

}  // namespace

const StageDef& CalibrateStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "calibrate";
    d.info.summary = "Targetless ring-camera intrinsics and camera-LiDAR extrinsics (edges + KDE)";
    d.info.doc =
        "Co-calibrates the ring camera and the LiDAR on the capture named by session.yaml's "
        "calibration: {station, state} (Miao et al. 2023, III-A): Mertens fusion of the bracket "
        "and Canny in the ring mask give camera edges; the station's gimbal states, stitched by "
        "GICP from the gimbal prior, give an azimuth/elevation reflectivity image whose Canny "
        "edges map back to 3-D edge points; Levenberg-Marquardt (Ceres) maximizes the KDE of "
        "the camera edges at the projected points, eq. (6)-(9), over rounds of decreasing "
        "bandwidth, then point-to-edge refinements; by default every gimbal state with images "
        "is one more view of the same points (all_states) and points hidden from the camera are "
        "left out (visibility_cell_deg). Writes W/calibrate/: calibration.yaml (with per-round "
        "cost, iterations and "
        "projection error, eq. (10)), fused.png, camera_edges.png, lidar_reflectivity.png, "
        "lidar_edges.png, overlay_before/after.png, cost_curves_h<bw>.csv/.svg, "
        "cloud_before/after.ply. With simulator truth the manifest holds the errors.";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<CalibrateOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::calibrate
