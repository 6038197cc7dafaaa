// calibrate_probe W: where the calibrate data pull the solution, measured at the simulator's
// TRUE calibration of an ingested simulated session (W/ingest, truth/ beside the session).
// For combinations of camera edges (sub-pixel / whole-pixel) and LiDAR edge points (stitched
// by GICP / by the true poses; as extracted / with the true range along their direction / only
// those the camera sees) it reports the projection error at the truth, the signed distance of
// the projected points from the nearest camera edge (mean, per ring sector and edge
// orientation), and the point-to-edge least-squares optimum started at the truth: a data bias
// shows as an optimum away from the truth. Debug tool, not a benchmark (docs/calibrate.md).
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>

#include "bench/calibrate_probe_analysis.h"
#include "formats/calibration.h"
#include "formats/pcd.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/stations.h"
#include "formats/yaml_util.h"
#include "sim/camera.h"
#include "sim/config.h"
#include "sim/ray_caster.h"
#include "sim/session_sim.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/calibrate/outputs.h"
#include "stages/calibrate/solver.h"
#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"
#include "stages/common/options.h"

using namespace hm;
using namespace hm::calibrate;

using namespace hm::calibrate::probe;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: calibrate_probe W [blur_px] [panorama_rows] [occlusion_window_px]\n");
    return 2;
  }
  const std::string W = argv[1];
  const bool orient = std::getenv("PROBE_ORIENT") != nullptr;
  const auto index = formats::ReadSessionIndex(W + "/ingest/index.json");
  if (!index.has_truth) {
    std::fprintf(stderr, "no truth/\n");
    return 1;
  }
  formats::Diagnostics diag;
  const auto meta = formats::SessionMetaFromYaml(formats::LoadYamlFile(index.session_yaml),
                                                 index.session_yaml, &diag);
  const formats::IndexedStation* st = nullptr;
  for (const auto& s : index.stations)
    if (s.id == meta.calibration.station) st = &s;
  const int cal_state = meta.calibration.state;
  const formats::Calibration truth =
      formats::ReadCalibration(index.truth_dir + "/calibration.yaml");

  // Camera edges as the stage makes them (configs/defaults.yaml values).
  std::vector<Frame> bracket;
  for (const auto& im : st->images)
    if (im.state == cal_state) bracket.push_back(ReadImage(im.path));
  const Image8 fused = FuseExposures(bracket, DefaultOptions<CalibrateOptions>("calibrate").fusion);
  const double blur = argc > 2 ? std::atof(argv[2]) : 1.0;
  const double c_lo =
      std::getenv("PROBE_CANNY_LOW") ? std::atof(std::getenv("PROBE_CANNY_LOW")) : 30;
  const CameraEdgeOptions ceo{c_lo, 3 * c_lo, blur, 8};
  const Image8 edges = CameraEdges(fused, meta.camera.image, meta.camera.intrinsics, ceo);
  const EdgeSet q_sub = SubpixelEdges(fused, edges, blur), q_int = EdgeSetFromImage(edges);
  const Gradient grad = MakeGradient(fused, blur);

  // The states: truth poses and the stage's GICP stitching.
  std::map<int, Eigen::Isometry3d> map_from_lidar;
  const auto truth_stations = formats::ReadStations(index.truth_dir + "/stations.yaml");
  if (const formats::StationPoses* ts = formats::FindStation(truth_stations, st->id)) {
    for (const auto& x : ts->states) map_from_lidar[x.state] = x.map_from_lidar;
  }
  std::vector<StateCloud> states;
  int reference = 0;
  std::vector<Eigen::Vector3f> xyz_truth;
  std::vector<float> in_truth;
  const Eigen::Isometry3d map_from_ref = map_from_lidar.at(cal_state);
  for (const auto& scan : st->scans) {
    const auto pc = formats::ReadPcd(scan.path);
    const auto* in = pc.Find("intensity");
    StateCloud s;
    s.base_from_lidar =
        BaseFromLidar(meta.gimbal.base_from_yaw, meta.gimbal.yaw_from_pitch,
                      meta.gimbal.pitch_from_lidar, scan.pitch_deg * kDeg, scan.yaw_deg * kDeg);
    const Eigen::Isometry3f T =
        (map_from_ref.inverse() * map_from_lidar.at(scan.state)).cast<float>();
    for (size_t i = 0; i < pc.size(); ++i) {
      s.xyz.push_back(pc.xyz[i].cast<float>());
      s.intensity.push_back(float(in->values[i]));
      xyz_truth.push_back(T * s.xyz.back());
      in_truth.push_back(s.intensity.back());
    }
    if (scan.state == cal_state) reference = int(states.size());
    states.push_back(std::move(s));
  }
  const StitchOptions sto{0.05, 0.3, 50, 20, 1e-3, 1e-6, 1e-6, 100};
  const StitchResult gicp = StitchStates(states, reference, sto);
  const int prow = argc > 3 ? std::atoi(argv[3]) : 1000;
  const int occ_w = argc > 4 ? std::atoi(argv[4]) : 0;
  const LidarEdgeOptions leo{prow, 2 * prow, 0.03, 0.3, 1.0, 20, 60, 0.02, 20000, occ_w, 0.05};
  const LidarEdges le_gicp = ExtractLidarEdges(gicp.xyz, gicp.intensity, leo);
  const LidarEdges le_truth = ExtractLidarEdges(xyz_truth, in_truth, leo);

  // The true scene (rebuilt from truth/sim.yaml) for ranges and visibility.
  const YAML::Node simy = formats::LoadYamlFile(index.truth_dir + "/sim.yaml");
  YAML::Node resolved;
  sim::SimOptions so = sim::BindSimOptions(simy["options"], &resolved);
  so.seed = simy["seed"].as<uint64_t>();
  const sim::Scenario sc = sim::PrepareScenario(so, nullptr);
  const sim::RayCaster caster(sc.scene);
  const Eigen::Vector3d cam_origin = map_from_ref * truth.camera_from_lidar.inverse().translation();
  auto variants = [&](const std::vector<Eigen::Vector3d>& P, std::vector<Eigen::Vector3d>* ranged,
                      std::vector<Eigen::Vector3d>* visible) {
    double sum = 0, n = 0, far = 0;
    for (const auto& p : P) {
      const Eigen::Vector3d pm = map_from_ref * p;
      const Eigen::Vector3d dir = (pm - map_from_ref.translation()).normalized();
      sim::Hit h;
      if (!caster.Cast(map_from_ref.translation(), dir, &h)) continue;
      const double err = p.norm() - h.range;
      sum += err, n += 1, far += std::abs(err) > 0.05;
      ranged->push_back(p.normalized() * h.range);
      sim::Hit hc;
      const Eigen::Vector3d to = pm - cam_origin;
      if (caster.Cast(cam_origin, to, &hc) && hc.range > to.norm() - 0.03) visible->push_back(p);
    }
    std::printf(
        "range of P - true range: mean %.4f m, %.1f %% off by > 5 cm; %zu of %zu seen "
        "by the camera\n",
        sum / n, 100 * far / n, visible->size(), P.size());
  };
  std::printf("camera edges: %zu; LiDAR edge points: GICP %zu, truth-stitched %zu\n",
              q_sub.q.size(), le_gicp.points.size(), le_truth.points.size());
  std::vector<Eigen::Vector3d> r_g, v_g, r_t, v_t, rv_t;
  variants(le_gicp.points, &r_g, &v_g);
  variants(le_truth.points, &r_t, &v_t);
  {
    std::vector<Eigen::Vector3d> dummy;
    variants(v_t, &rv_t, &dummy);
  }
  // Ideal camera edges: a noise-free render at `ss`× the resolution (point-sampled like the
  // simulator), Canny on it, positions mapped back to the image's pixels.
  const int ss = std::getenv("PROBE_SS") ? std::atoi(std::getenv("PROBE_SS")) : 4;
  formats::Calibration big = truth;
  big.image.rows *= ss;
  big.image.cols *= ss;
  big.image.ring_min_px *= ss;
  big.image.ring_max_px *= ss;
  big.intrinsics.u0 = ss * truth.intrinsics.u0 + 0.5 * (ss - 1);
  big.intrinsics.v0 = ss * truth.intrinsics.v0 + 0.5 * (ss - 1);
  for (auto& a : big.intrinsics.a) a *= ss;
  const sim::Radiance rad = sim::RenderRadiance(
      sc.scene, caster, big, map_from_ref * truth.camera_from_lidar.inverse(), so.camera);
  cv::Mat ideal(rad.rows, rad.cols, CV_8U);
  const double gain = so.camera.exposure_us / so.camera.saturation_us;
  for (int i = 0; i < rad.rows * rad.cols; ++i) {
    const double lum =
        0.299 * rad.rgb[3 * i] + 0.587 * rad.rgb[3 * i + 1] + 0.114 * rad.rgb[3 * i + 2];
    ideal.data[i] = uint8_t(std::lround(255 * std::pow(std::clamp(gain * lum, 0.0, 1.0), 1 / 2.2)));
  }
  cv::Mat ideal_edges;
  cv::GaussianBlur(ideal, ideal, cv::Size(0, 0), 0.5 * ss);
  cv::Canny(ideal, ideal_edges, 30 / 4.0, 90 / 4.0, 3, true);  // ss-fold blur: weaker gradients
  EdgeSet q_ideal{fused.rows, fused.cols, {}, {}};
  for (int u = 0; u < ideal_edges.rows; ++u)
    for (int v = 0; v < ideal_edges.cols; ++v) {
      if (!ideal_edges.at<uint8_t>(u, v)) continue;
      const Eigen::Vector2d q((u - 0.5 * (ss - 1)) / ss, (v - 0.5 * (ss - 1)) / ss);
      const double r =
          (q - Eigen::Vector2d(meta.camera.intrinsics.u0, meta.camera.intrinsics.v0)).norm();
      if (r < meta.camera.image.ring_min_px + 8 || r > meta.camera.image.ring_max_px - 8) continue;
      q_ideal.q.push_back(q);
    }
  std::printf("ideal camera edges: %zu (at %dx)\n", q_ideal.q.size(), ss);
  {
    // Actual camera edges against the ideal ones: signed offset along the gradient.
    const EdgeDistance di = BuildEdgeDistance(q_ideal);
    double sum = 0, n = 0, sum_abs = 0, sec[8][2] = {};
    const Eigen::Vector2d c0(truth.intrinsics.u0, truth.intrinsics.v0);
    for (const auto& q : q_sub.q) {
      const int u = int(std::lround(q.x())), v = int(std::lround(q.y()));
      const int k = di.nearest[size_t(u) * di.cols + v];
      if (k < 0) continue;
      const Eigen::Vector2d o = q - di.q[size_t(k)];
      if (o.norm() > 1.5) continue;
      Eigen::Vector2d g = grad.At(q);
      if (g.norm() < 1e-6) continue;
      g.normalize();
      const Eigen::Vector2d rad_dir = (q - c0).normalized();
      const double e = g.dot(o) * (g.dot(rad_dir) >= 0 ? 1 : -1);  // outward-signed
      sum += e, sum_abs += std::abs(g.dot(o)), n += 1;
      const int s =
          std::clamp(int((std::atan2(rad_dir.y(), rad_dir.x()) + M_PI) / (2 * M_PI) * 8), 0, 7);
      sec[s][0] += e, sec[s][1] += 1;
    }
    std::printf(
        "camera edges vs ideal: %g matched, mean outward offset %.3f px, mean |normal "
        "offset| %.3f px; per sector:",
        n, sum / n, sum_abs / n);
    for (int s = 0; s < 8; ++s) std::printf(" %.3f", sec[s][0] / std::max(1.0, sec[s][1]));
    std::printf("\n");
  }
  std::vector<Eigen::Vector3d> p_no_yellow, p_no_red;
  std::vector<Eigen::Vector3d> p_matched;  // P whose ideal camera edge the image also shows
  {
    const EdgeDistance di = BuildEdgeDistance(q_ideal), da = BuildEdgeDistance(q_sub);
    int n = 0, both = 0, cam_missing = 0, lidar_only = 0, mid = 0;
    for (const auto& p : le_gicp.points) {
      Eigen::Vector2d uv;
      if (!Proj(truth, p, &uv)) continue;
      const size_t k = size_t(std::lround(uv.x())) * di.cols + size_t(std::lround(uv.y()));
      const double d_i = di.nearest[k] < 0 ? 1e9 : (uv - di.q[size_t(di.nearest[k])]).norm();
      const double d_a = da.nearest[k] < 0 ? 1e9 : (uv - da.q[size_t(da.nearest[k])]).norm();
      ++n;
      if (d_i <= 1.5) p_no_yellow.push_back(p);
      if (!(d_i < 0.7 && d_a > 2.0)) p_no_red.push_back(p);
      if (d_i > 1.5) {
        ++lidar_only;
      } else if (d_i < 0.7 && d_a < 1.0) {
        ++both;
        p_matched.push_back(p);
      } else if (d_i < 0.7 && d_a > 2.0) {
        ++cam_missing;
      } else {
        ++mid;
      }
    }
    if (const char* ov = std::getenv("PROBE_OVERLAY")) {
      // x4 overlay at the truth: image edges cyan; P green (on an ideal edge the image shows),
      // red (on an ideal edge the image misses), yellow (no ideal edge near), grey (other).
      const int k = 4;
      cv::Mat bgr(fused.rows, fused.cols, CV_8UC3, const_cast<uint8_t*>(fused.data.data())), ov4;
      cv::resize(bgr, ov4, cv::Size(), k, k, cv::INTER_NEAREST);
      ov4 *= 0.4;
      auto dot = [&](const Eigen::Vector2d& uv, cv::Scalar c, int r) {
        cv::circle(ov4, cv::Point(int(k * uv.y() + k / 2), int(k * uv.x() + k / 2)), r, c, -1);
      };
      for (const auto& q : q_sub.q) dot(q, cv::Scalar(255, 255, 0), 1);
      for (const auto& p : le_gicp.points) {
        Eigen::Vector2d uv;
        if (!Proj(truth, p, &uv)) continue;
        const size_t kk = size_t(std::lround(uv.x())) * di.cols + size_t(std::lround(uv.y()));
        const double d_i = di.nearest[kk] < 0 ? 1e9 : (uv - di.q[size_t(di.nearest[kk])]).norm();
        const double d_a = da.nearest[kk] < 0 ? 1e9 : (uv - da.q[size_t(da.nearest[kk])]).norm();
        cv::Scalar c(128, 128, 128);
        if (d_i > 1.5)
          c = cv::Scalar(0, 255, 255);
        else if (d_i < 0.7 && d_a < 1.0)
          c = cv::Scalar(0, 255, 0);
        else if (d_i < 0.7 && d_a > 2.0)
          c = cv::Scalar(0, 0, 255);
        dot(uv, c, 2);
      }
      Image8 out{ov4.rows, ov4.cols, 3, std::vector<uint8_t>(ov4.data, ov4.data + ov4.total() * 3)};
      WritePng(ov, out);
    }
    std::printf(
        "P at truth: %d in ring; on an ideal edge and near an image edge %d, on an ideal "
        "edge the image misses %d, no ideal edge within 1.5 px %d, other %d\n",
        n, both, cam_missing, lidar_only, mid);
  }
  {
    // Ideal LiDAR edges: a noise-free dense cloud cast from the reference LiDAR origin (2x2 rays
    // per panorama pixel, elevation +-50 deg), reflectivity 150 nir cos(i), through the stage's
    // edge extraction.
    std::vector<Eigen::Vector3f> ix;
    std::vector<float> ii;
    const int R = leo.rows, C = leo.cols;
    std::vector<std::vector<std::pair<Eigen::Vector3f, float>>> rows(static_cast<size_t>(R));
#pragma omp parallel for schedule(dynamic, 4)
    for (int r = R * 2 / 9; r < R * 7 / 9; ++r) {
      for (int c = 0; c < C; ++c) {
        for (int sr = 0; sr < 2; ++sr) {
          for (int sc2 = 0; sc2 < 2; ++sc2) {
            const double el = M_PI / 2 - (r + 0.25 + 0.5 * sr) / R * M_PI;
            const double az = (c + 0.25 + 0.5 * sc2) / C * 2 * M_PI - M_PI;
            const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                    std::sin(el));
            sim::Hit h;
            const Eigen::Vector3d dm = map_from_ref.linear() * d;
            if (!caster.Cast(map_from_ref.translation(), dm, &h)) continue;
            const double ci = std::abs(h.normal.dot(dm));
            rows[size_t(r)].push_back(
                {(h.range * d).cast<float>(), float(150 * sc.scene.Nir(h.face, h.point) * ci)});
          }
        }
      }
    }
    for (const auto& row : rows)
      for (const auto& x : row) ix.push_back(x.first), ii.push_back(x.second);
    const LidarEdges le_ideal = ExtractLidarEdges(ix, ii, leo);
    std::printf("ideal LiDAR edge points: %zu from %zu rays\n", le_ideal.points.size(), ix.size());
    Analyze("ideal P, sub-pixel Q", q_sub, grad, le_ideal.points, truth, orient);
    Analyze("ideal P, ideal Q", q_ideal, grad, le_ideal.points, truth, orient);
  }
  Analyze("GICP-stitched P without those far from ideal edges, sub-pixel Q", q_sub, grad,
          p_no_yellow, truth, orient);
  Analyze("GICP-stitched P without those on edges the image misses, sub-pixel Q", q_sub, grad,
          p_no_red, truth, orient);
  Analyze("GICP-stitched P matched (diagnostic), sub-pixel Q", q_sub, grad, p_matched, truth,
          orient);
  Analyze("GICP-stitched P, ideal Q", q_ideal, grad, le_gicp.points, truth, orient);
  Analyze("truth-stitched P, true range, ideal Q", q_ideal, grad, r_t, truth, orient);
  Analyze("GICP-stitched P, sub-pixel Q", q_sub, grad, le_gicp.points, truth, orient);
  Analyze("GICP-stitched P, whole-pixel Q", q_int, grad, le_gicp.points, truth, orient);
  Analyze("truth-stitched P, sub-pixel Q", q_sub, grad, le_truth.points, truth, orient);
  Analyze("truth-stitched P with true range, sub-pixel Q", q_sub, grad, r_t, truth, orient);
  Analyze("truth-stitched P seen by the camera, sub-pixel Q", q_sub, grad, v_t, truth, orient);
  Analyze("truth-stitched P seen, true range, sub-pixel Q", q_sub, grad, rv_t, truth, orient);
  return 0;
}
