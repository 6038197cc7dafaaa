// What the calibrate adapter reports (with paths): the manifest's metrics and the log lines of
// each step, calibration.yaml with the solve's rounds and coverage, and the diagnostics
// (overlays, coverage picture, cost curves, colorized clouds) in W/calibrate/.
#pragma once

#include <string>
#include <vector>

#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/inputs.h"
#include "stages/common/stage.h"

namespace hm::calibrate {

// The calibration capture's camera edges (found in `seconds`, fusion included): metrics, log,
// fused.png and camera_edges.png.
void ReportCameraView(const CameraView& v, double seconds, const CalibrateOptions& opt,
                      RunContext& ctx);
// Each stitched state's GICP correction (and its error against truth, NaN when unknown).
void ReportStitch(const formats::IndexedStation& st, const StitchResult& stitched,
                  const std::vector<double>& truth_deg, RunContext& ctx);
// The LiDAR edges (found in `seconds`): metrics, log, lidar_reflectivity.png and
// lidar_edges.png.
void ReportLidarEdges(const LidarEdges& le, double seconds, size_t stitched_points, size_t states,
                      RunContext& ctx);
// The solve's figures into the metrics.
void ReportSolve(const SolveResult& res, size_t views, RunContext& ctx);
// Where the result's intrinsics are supported (coverage.h) into the metrics and the log;
// `*warning` set below min_ring_coverage.
RingCoverage Coverage(const std::vector<View>& views, const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3f>& cloud, const formats::Calibration& cal,
                      const CalibrateOptions& opt, RunContext& ctx, std::string* warning);
// calibration.yaml: the result with the rounds, the projection errors and the coverage.
void WriteCalibrationYaml(const SolveResult& res, const RingCoverage& coverage,
                          const std::string& coverage_warning, size_t lidar_edge_points,
                          size_t camera_edge_pixels, const CalibrateOptions& opt, RunContext& ctx);
// overlay_before/after.png, coverage.png, cost_curves_h<bw>.csv/.svg, cloud_before/after.ply;
// every file written (calibration.yaml and the PNGs above included) an output of the manifest.
void WriteDiagnostics(const CameraView& ref_view, const LidarEdges& le, const StitchResult& st,
                      const formats::Calibration& initial, const formats::Calibration& cal,
                      const RingCoverage& coverage, const CalibrateOptions& opt, RunContext& ctx);

}  // namespace hm::calibrate
