#include "stages/calibrate/results.h"

#include <cmath>

#include "formats/csv.h"
#include "formats/yaml_util.h"
#include "stages/calibrate/outputs.h"

namespace hm::calibrate {
namespace {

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

}  // namespace

void ReportCameraView(const CameraView& v, double seconds, const CalibrateOptions& opt,
                      RunContext& ctx) {
  nlohmann::json& metrics = ctx.metrics();
  const size_t n_q = v.edges.q.size();
  metrics["fusion_s"] = v.fusion_s;
  metrics["camera_edges_s"] = seconds - v.fusion_s;
  metrics["camera_edge_pixels"] = n_q;
  metrics["camera_grey"] = v.grey;
  metrics["camera_bits"] = v.bits;
  metrics["canny_low"] = v.canny.low;
  metrics["canny_high"] = v.canny.high;
  metrics["camera_gradient_median"] = v.canny.median;
  ctx.log().info(
      "camera: {} {}-bit {} image(s) fused, Canny {:.1f}/{:.1f} ({}), {} edge pixels in the ring",
      v.bracket, v.bits, v.grey ? "grey" : "colour", v.canny.low, v.canny.high,
      v.canny.from_gradient ? fmt::format("{:.2f} x the median gradient {:.1f}",
                                          opt.camera_edges.high_per_median, v.canny.median)
                            : std::string("fixed"),
      n_q);
  WritePng(ctx.StagePath("fused.png"), v.fused);
  WritePng(ctx.StagePath("camera_edges.png"), v.edge_image);
}

void ReportStitch(const formats::IndexedStation& st, const StitchResult& stitched,
                  const std::vector<double>& truth_deg, RunContext& ctx) {
  nlohmann::json stitch_json = nlohmann::json::array();
  for (size_t i = 0; i < stitched.correction_deg.size(); ++i) {
    ctx.log().info(
        "stitch: state {} moved {:.3f} deg from the gimbal prior (GICP {}){}", st.scans[i].state,
        stitched.correction_deg[i], stitched.converged[i] ? "converged" : "did not converge",
        std::isnan(truth_deg[i]) ? std::string()
                                 : fmt::format("; {:.3f} deg from the truth", truth_deg[i]));
    nlohmann::json sj = {{"state", st.scans[i].state},
                         {"correction_deg", stitched.correction_deg[i]},
                         {"converged", bool(stitched.converged[i])}};
    if (!std::isnan(truth_deg[i])) sj["truth_error_deg"] = truth_deg[i];
    stitch_json.push_back(sj);
  }
  ctx.metrics()["stitch"] = stitch_json;
}

void ReportLidarEdges(const LidarEdges& le, double seconds, size_t stitched_points, size_t states,
                      RunContext& ctx) {
  ctx.metrics()["lidar_edges_s"] = seconds;
  ctx.metrics()["lidar_edge_points"] = le.points.size();
  ctx.log().info(
      "lidar: {} points stitched from {} states, {} edge pixels, {} edge points after "
      "sampling",
      stitched_points, states, le.edge_pixels, le.points.size());
  WritePng(ctx.StagePath("lidar_reflectivity.png"), le.reflectivity);
  WritePng(ctx.StagePath("lidar_edges.png"), le.edges);
}

void ReportSolve(const SolveResult& res, size_t views, RunContext& ctx) {
  nlohmann::json& metrics = ctx.metrics();
  metrics["views"] = views;
  metrics["view_projection_error_px"] = res.view_projection_error_px;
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
}

RingCoverage Coverage(const std::vector<View>& views, const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3f>& cloud, const formats::Calibration& cal,
                      const CalibrateOptions& opt, RunContext& ctx, std::string* warning) {
  const SolveOptions& so = opt.solve;
  std::vector<Eigen::Isometry3d> lidar_from_ref;
  std::vector<std::vector<char>> visible;
  for (const View& v : views) {
    lidar_from_ref.push_back(v.lidar_from_ref);
    visible.push_back(so.visibility_cell_deg > 0
                          ? VisibleFromCamera(cloud, points,
                                              cal.camera_from_lidar * v.lidar_from_ref,
                                              so.visibility_cell_deg, so.visibility_tolerance)
                          : std::vector<char>());
  }
  const RingCoverage c = ComputeCoverage(lidar_from_ref, points, visible, cal, opt.coverage);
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

void WriteCalibrationYaml(const SolveResult& res, const RingCoverage& coverage,
                          const std::string& coverage_warning, size_t lidar_edge_points,
                          size_t camera_edge_pixels, const CalibrateOptions& opt, RunContext& ctx) {
  YAML::Node extra;
  extra["coverage"] =
      CoverageYaml(coverage, opt.coverage.min_points, opt.min_ring_coverage, coverage_warning);
  extra["rounds"] = RoundsYaml(res);
  extra["initial_projection_error_px"] = res.initial_projection_error_px;
  extra["projection_error_px"] = res.projection_error_px;
  extra["projection_error_definition"] =
      "eq. (10): mean Euclidean distance to the nearest camera edge pixel, largest " +
      formats::FormatDouble(100 * opt.solve.trim_fraction) + " % dropped";
  extra["parameters_at_bounds"] = res.at_bounds;
  extra["lidar_edge_points"] = int(lidar_edge_points);
  extra["camera_edge_pixels"] = int(camera_edge_pixels);
  formats::WriteCalibration(ctx.StagePath("calibration.yaml"), res.calibration, extra);
}

void WriteDiagnostics(const CameraView& ref_view, const LidarEdges& le, const StitchResult& st,
                      const formats::Calibration& initial, const formats::Calibration& cal,
                      const RingCoverage& coverage, const CalibrateOptions& opt, RunContext& ctx) {
  const Image8& fused = ref_view.fused;
  WritePng(ctx.StagePath("overlay_before.png"),
           Overlay(fused, ref_view.edge_image, le.points, initial));
  WritePng(ctx.StagePath("overlay_after.png"), Overlay(fused, ref_view.edge_image, le.points, cal));
  WritePng(ctx.StagePath("coverage.png"), CoverageImage(fused, coverage, cal));
  std::vector<std::string> outs = {
      "calibration.yaml", "fused.png",          "camera_edges.png",  "lidar_reflectivity.png",
      "lidar_edges.png",  "overlay_before.png", "overlay_after.png", "coverage.png"};
  const SolveOptions& so = opt.solve;
  for (double h_ref : opt.curve_bandwidths_px) {
    const double h = ScaledBandwidth(so, h_ref, initial.image.rows);
    const KdeGrid grid =
        BuildKde(ref_view.edges, h, KernelFromName(so.kernel), so.step_per_bandwidth);
    const auto curves = CostCurves(grid, le.points, cal, so, opt.curve_steps,
                                   opt.curve_rotation_deg, opt.curve_translation_m);
    const std::string stem = "cost_curves_h" + formats::FormatDouble(h_ref);
    WriteCurves(ctx.StagePath(stem + ".csv"), ctx.StagePath(stem + ".svg"), curves, h);
    outs.push_back(stem + ".csv");
    outs.push_back(stem + ".svg");
  }
  const size_t nb = WriteColoredCloud(ctx.StagePath("cloud_before.ply"), st.xyz, fused, initial);
  const size_t na = WriteColoredCloud(ctx.StagePath("cloud_after.ply"), st.xyz, fused, cal);
  ctx.log().info("colorized clouds: {} points before, {} after", nb, na);
  outs.push_back("cloud_before.ply");
  outs.push_back("cloud_after.ply");
  for (const auto& f : outs) ctx.AddOutput(ctx.StagePath(f));
}

}  // namespace hm::calibrate
