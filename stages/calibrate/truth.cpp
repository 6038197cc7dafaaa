// calibrate against the simulator's truth, read file by file where present: truth/stations.yaml
// gives the stitched states' errors, truth/calibration.yaml the calibration's. A session with a
// truth/ directory missing either file (a real capture with a surveyed calibration, say) runs
// and skips those figures, naming the file in the log.
#include <filesystem>
#include <map>

#include "formats/calibration.h"
#include "formats/stations.h"
#include "stages/calibrate/inputs.h"
#include "stages/calibrate/solver.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

// The truth file `name` when the session has it (logged when truth/ exists but it does not).
std::string TruthFile(const formats::SessionIndex& index, const std::string& name,
                      RunContext& ctx) {
  if (!index.has_truth) return "";
  const std::string path = index.truth_dir + "/" + name;
  if (std::filesystem::exists(path)) return path;
  ctx.log().info("truth: {} absent; the figures it gives are not computed", path);
  return "";
}

}  // namespace

std::vector<double> StitchTruthDeg(const formats::SessionIndex& index,
                                   const formats::IndexedStation& st, int reference,
                                   const StitchResult& stitched, RunContext& ctx) {
  std::vector<double> out(stitched.ref_from_state.size(), NAN);
  const std::string spath = TruthFile(index, "stations.yaml", ctx);
  if (spath.empty()) return out;
  const std::vector<formats::StationPoses> truth = formats::ReadStations(spath);
  ctx.AddInput(spath);
  std::map<int, Eigen::Isometry3d> map_from_lidar;
  if (const formats::StationPoses* ts = formats::FindStation(truth, st.id)) {
    for (const auto& x : ts->states) map_from_lidar[x.state] = x.map_from_lidar;
  }
  const auto ref = map_from_lidar.find(st.scans[size_t(reference)].state);
  for (size_t i = 0; i < out.size() && ref != map_from_lidar.end(); ++i) {
    const auto it = map_from_lidar.find(st.scans[i].state);
    if (it == map_from_lidar.end()) continue;
    out[i] = RotationAngle(stitched.ref_from_state[i], ref->second.inverse() * it->second) / kDeg;
  }
  return out;
}

void TruthMetrics(const formats::SessionIndex& index, const formats::Calibration& cal,
                  const formats::Calibration& initial, const RingCoverage& coverage,
                  RunContext& ctx) {
  const std::string tpath = TruthFile(index, "calibration.yaml", ctx);
  if (tpath.empty()) return;
  const formats::Calibration truth = formats::ReadCalibration(tpath);
  ctx.AddInput(tpath);
  nlohmann::json& m = ctx.metrics();
  // Rotation in the canonical gauge (the affine's image rotation moved into R; the two are the
  // same motion of the image, see CanonicalGauge), and raw.
  const formats::Calibration cg = CanonicalGauge(cal), tg = CanonicalGauge(truth);
  const double rot = RotationAngle(cg.camera_from_lidar, tg.camera_from_lidar) / kDeg;
  const double tr = TranslationDistance(cal.camera_from_lidar, truth.camera_from_lidar);
  const double intr = IntrinsicsDifferencePx(truth, cal.intrinsics, 1);
  // Over the part of the ring the LiDAR edge points cover (coverage.h): elsewhere r(θ) is
  // extrapolated and no data can check it.
  const double intr_cov = IntrinsicsDifferencePx(
      truth, cal.intrinsics, 1, [&](const Eigen::Vector3d& ray) { return coverage.Covered(ray); });
  m["truth_rotation_error_deg"] = rot;
  m["truth_rotation_error_raw_deg"] =
      RotationAngle(cal.camera_from_lidar, truth.camera_from_lidar) / kDeg;
  m["truth_translation_error_m"] = tr;
  m["truth_intrinsics_max_px"] = intr;
  m["truth_intrinsics_covered_max_px"] = intr_cov;
  m["truth_intrinsics_gauge_max_px"] = IntrinsicsDifferencePx(tg, cg.intrinsics, 1);
  const formats::Calibration ig = CanonicalGauge(initial);
  m["initial_rotation_error_deg"] =
      RotationAngle(ig.camera_from_lidar, tg.camera_from_lidar) / kDeg;
  m["initial_translation_error_m"] =
      TranslationDistance(initial.camera_from_lidar, truth.camera_from_lidar);
  m["initial_intrinsics_max_px"] = IntrinsicsDifferencePx(truth, initial.intrinsics, 1);
  ctx.log().info(
      "against truth: rotation {:.4f} deg, translation {:.4f} m, intrinsics {:.3f} px ({:.3f} px "
      "over the covered ring) (initial: {:.3f} deg, {:.4f} m, {:.3f} px)",
      rot, tr, intr, intr_cov, m["initial_rotation_error_deg"].get<double>(),
      m["initial_translation_error_m"].get<double>(), m["initial_intrinsics_max_px"].get<double>());
}

}  // namespace hm::calibrate
