// The calibrate stage's inputs: the capture's station, the gimbal-state clouds, the brackets.
#include "stages/calibrate/inputs.h"

#include <chrono>

#include "formats/pcd.h"
#include "stages/calibrate/outputs.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {

const formats::IndexedStation& CaptureStation(const formats::SessionIndex& index,
                                              const formats::SessionMeta& meta,
                                              const std::string& file) {
  if (!meta.calibration.present) {
    throw DataError(file + ": no 'calibration: {station, state}' entry; calibrate needs one");
  }
  for (const auto& s : index.stations) {
    if (s.id == meta.calibration.station) return s;
  }
  throw DataError(file + ": calibration.station '" + meta.calibration.station +
                  "' is not a station of the session");
}

std::vector<StateCloud> ReadStates(const formats::IndexedStation& st, const formats::SessionMeta& m,
                                   RunContext& ctx, int* reference) {
  std::vector<StateCloud> states;
  *reference = -1;
  for (const auto& scan : st.scans) {
    const formats::PointCloud pc = formats::ReadPcd(scan.path);
    ctx.AddInput(scan.path);
    const formats::ScalarField* in = pc.Find("intensity");
    if (!in) throw DataError(scan.path + ": no intensity field");
    StateCloud s;
    s.base_from_lidar =
        BaseFromLidar(m.gimbal.base_from_yaw, m.gimbal.yaw_from_pitch, m.gimbal.pitch_from_lidar,
                      scan.pitch_deg * kDeg, scan.yaw_deg * kDeg);
    s.xyz.reserve(pc.size());
    for (size_t i = 0; i < pc.size(); ++i) {
      s.xyz.push_back(pc.xyz[i].cast<float>());
      s.intensity.push_back(float(in->values[i]));
    }
    if (scan.state == m.calibration.state) *reference = int(states.size());
    states.push_back(std::move(s));
  }
  if (*reference < 0) {
    throw DataError("session.yaml: calibration.state " + std::to_string(m.calibration.state) +
                    " has no scan at station " + st.id);
  }
  return states;
}

CameraView ReadCameraView(const formats::IndexedStation& st, int state,
                          const formats::SessionMeta& meta, const CalibrateOptions& opt,
                          RunContext& ctx) {
  CameraView v;
  v.state = state;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Frame> bracket;
  std::string first;
  for (const auto& im : st.images) {
    if (im.state != state) continue;
    bracket.push_back(ReadImage(im.path));
    ctx.AddInput(im.path);
    const Frame& f = bracket.back();
    if (first.empty()) first = im.path;
    if (f.rows != meta.camera.image.rows || f.cols != meta.camera.image.cols ||
        f.bits != bracket[0].bits) {
      throw DataError(im.path + ": " + std::to_string(f.rows) + "x" + std::to_string(f.cols) + " " +
                      std::to_string(f.bits) + "-bit image in a bracket of " +
                      std::to_string(meta.camera.image.rows) + "x" +
                      std::to_string(meta.camera.image.cols) + " " +
                      std::to_string(bracket[0].bits) + "-bit images (" + first + ")");
    }
  }
  v.bracket = int(bracket.size());
  if (bracket.empty()) return v;
  v.bits = bracket[0].bits;
  FusionOptions fo = opt.fusion;
  fo.ring_u0 = meta.camera.intrinsics.u0;
  fo.ring_v0 = meta.camera.intrinsics.v0;
  fo.ring_radius_px = meta.camera.image.ring_max_px;
  v.fused = FuseExposures(bracket, fo);
  v.grey = v.fused.channels == 1;
  v.fusion_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const CameraEdgeOptions& ceo = opt.camera_edges;
  v.edge_image = CameraEdges(v.fused, meta.camera.image, meta.camera.intrinsics, ceo, &v.canny);
  v.edges = opt.subpixel_edges ? SubpixelEdges(v.fused, v.edge_image, ceo.blur_px)
                               : EdgeSetFromImage(v.edge_image);
  if (opt.solve.refine_iterations > 0) AddEdgeNormals(v.fused, ceo.blur_px, &v.edges);
  return v;
}

std::vector<CameraView> MoreViews(const formats::IndexedStation& st, int reference,
                                  const formats::SessionMeta& meta, const CalibrateOptions& opt,
                                  RunContext& ctx) {
  std::vector<CameraView> more;
  for (size_t i = 0; i < st.scans.size(); ++i) {
    if (int(i) == reference) continue;
    CameraView v = ReadCameraView(st, st.scans[i].state, meta, opt, ctx);
    if (v.bracket == 0) continue;
    v.state = int(i);  // index into the stitched states
    if (int(v.edges.q.size()) < opt.min_camera_edges) {
      ctx.log().warn("state {}: {} camera edge pixels (< min_camera_edges), not used",
                     st.scans[i].state, v.edges.q.size());
      continue;
    }
    more.push_back(std::move(v));
  }
  return more;
}

formats::Calibration InitialGuess(const formats::SessionMeta& meta, int poly_degree,
                                  const std::string& file) {
  formats::Calibration initial;
  initial.camera_from_lidar = meta.CameraFromLidarInitial();
  initial.intrinsics = meta.camera.intrinsics;
  initial.image = meta.camera.image;
  if (int(initial.intrinsics.a.size()) > poly_degree + 1) {
    throw DataError(file + ": rig.camera.intrinsics.a has " +
                    std::to_string(initial.intrinsics.a.size()) +
                    " coefficients, more than poly_degree + 1");
  }
  initial.intrinsics.a.resize(size_t(poly_degree + 1), 0.0);
  return initial;
}

}  // namespace hm::calibrate
