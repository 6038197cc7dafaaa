// The coarse stage adapter: reads W/ingest/ (index, session.yaml, imu.csv, the PCDs), runs the
// odometry (or maps with an external trajectory) and writes W/coarse/.
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "stages/coarse/coarse.h"
#include "stages/coarse/evaluation.h"
#include "stages/coarse/odometry.h"
#include "stages/coarse/outputs.h"
#include "stages/common/geometry.h"

namespace hm::coarse {
namespace fs = std::filesystem;

void CoarseOptions::Bind(OptionBinder& b) {
  b.String("mode", &mode,
           "lio: LiDAR-inertial IESKF; lidar_only: same code without IMU (constant velocity); "
           "external: map with external_trajectory",
           {"lio", "lidar_only", "external"});
  b.String("external_trajectory", &external_trajectory,
           "TUM file of map_from_base for mode external (relative to the working directory)");
  b.Int("num_threads", &num_threads, "",
        "Threads of the undistortion and correspondence search (results do not depend on it)", 1,
        64);
  b.Double("init_duration_s", &init_duration_s, "s", "Static window at the IMU start", 0.05, 30);
  b.Int("init_min_samples", &init_min_samples, "", "Fewest IMU samples in the static window", 5,
        100000);
  b.Double("init_max_gyro_std_radps", &init_max_gyro_std_radps, "rad/s",
           "Largest gyro spread in the static window", 0, 1);
  b.Double("init_max_acc_std_mps2", &init_max_acc_std_mps2, "m/s^2",
           "Largest accelerometer spread in the static window", 0, 5);
  b.Double("imu_max_gap_s", &imu_max_gap_s, "s",
           "Longest gap between two IMU samples that propagation bridges", 1e-3, 10);
  b.Double("gyro_noise_radps", &gyro_noise_radps, "rad/s", "Gyro white noise per sample", 1e-6, 1);
  b.Double("acc_noise_mps2", &acc_noise_mps2, "m/s^2", "Accelerometer white noise per sample", 1e-6,
           10);
  b.Double("gyro_bias_walk", &gyro_bias_walk, "rad/s/sqrt(s)", "Gyro bias random walk", 0, 1);
  b.Double("acc_bias_walk", &acc_bias_walk, "m/s^2/sqrt(s)", "Accelerometer bias random walk", 0,
           1);
  b.Double("init_gyro_bias_sigma", &init_gyro_bias_sigma, "rad/s", "Prior sigma of the gyro bias",
           1e-6, 1);
  b.Double("init_acc_bias_sigma", &init_acc_bias_sigma, "m/s^2",
           "Prior sigma of the accelerometer bias", 1e-6, 5);
  b.Double("init_gravity_sigma", &init_gravity_sigma, "m/s^2", "Prior sigma of gravity", 1e-6, 5);
  b.Double("min_range_m", &min_range_m, "m", "Nearer points are dropped", 0, 100);
  b.Double("max_range_m", &max_range_m, "m", "Farther points are dropped", 0.1, 1000);
  b.Double("scan_voxel_m", &scan_voxel_m, "m", "Downsampling of a frame for the update", 0.01, 10);
  b.Double("map_voxel_m", &map_voxel_m, "m", "Voxel edge of the odometry map", 0.05, 10);
  b.Int("map_max_points_per_voxel", &map_max_points_per_voxel, "", "Points per map voxel", 1, 1000);
  b.Double("map_min_spacing_m", &map_min_spacing_m, "m", "Least spacing of map points", 0, 10);
  b.Double("map_max_distance_m", &map_max_distance_m, "m",
           "Map voxels farther from the sensor are dropped", 1, 10000);
  b.Int("knn", &knn, "", "Neighbours of the plane fit", 3, 50);
  b.Double("max_neighbor_dist_m", &max_neighbor_dist_m, "m", "Farthest plane neighbour", 0.01, 10);
  b.Double("plane_max_residual_m", &plane_max_residual_m, "m",
           "Largest neighbour distance from its fitted plane", 0.001, 1);
  b.Double("plane_max_flatness", &plane_max_flatness, "",
           "Largest ratio of the smallest to the middle variance of plane neighbours", 1e-6, 1);
  b.Double("lidar_sigma_m", &lidar_sigma_m, "m", "Sigma of a point-to-plane residual", 1e-4, 1);
  b.Double("outlier_residual_m", &outlier_residual_m, "m", "Larger residuals are ignored", 0.001,
           10);
  b.Int("max_iterations", &max_iterations, "", "Iterations of the iterated update", 1, 100);
  b.Int("research_iterations", &research_iterations, "",
        "First iterations that search neighbours again (later ones only while the step is "
        "large)",
        1, 100);
  b.Double("converge_rot_rad", &converge_rot_rad, "rad", "Rotation step that ends iterating", 0, 1);
  b.Double("converge_trans_m", &converge_trans_m, "m", "Translation step that ends iterating", 0,
           1);
  b.Int("min_matched_points", &min_matched_points, "",
        "Fewer matched points: the frame keeps its prediction", 6, 1000000);
  b.Double("degenerate_min_eigenvalue", &degenerate_min_eigenvalue, "",
           "Eigenvalues of the unweighted point-to-plane information below this are degenerate "
           "directions, left to the prediction",
           0, 1e9);
  b.Double("cv_sigma_rot_rad", &cv_sigma_rot_rad, "rad",
           "lidar_only: prior sigma of the predicted rotation", 1e-6, 10);
  b.Double("cv_sigma_pos_m", &cv_sigma_pos_m, "m",
           "lidar_only: prior sigma of the predicted "
           "position",
           1e-6, 100);
  b.Double("output_voxel_m", &output_voxel_m, "m", "Voxel size of the written coarse map", 0.005,
           10);
  b.Double("svg_cell_m", &svg_cell_m, "m", "Cell size of the top-view picture", 0.01, 10);
  b.Double("rpe_distance_m", &rpe_distance_m, "m", "Distance of the relative pose error", 0.1,
           1000);
}

bool CoarseOptions::Check(std::string* why) const {
  if (mode == "external" && external_trajectory.empty()) {
    *why = "mode external needs external_trajectory (a TUM file)";
    return false;
  }
  if (max_range_m <= min_range_m) {
    *why = "max_range_m must exceed min_range_m";
    return false;
  }
  if (map_max_points_per_voxel < knn) {
    *why = "map_max_points_per_voxel must be at least knn";
    return false;
  }
  return true;
}

namespace {

std::vector<formats::ImuSample> ReadImu(const std::string& path) {
  const formats::CsvTable t = formats::ReadCsv(path);
  const std::vector<std::string> names = {"stamp", "gx", "gy", "gz", "ax", "ay", "az"};
  std::vector<size_t> col;
  for (const auto& n : names) {
    const int c = t.Column(n);
    if (c < 0) throw formats::FormatError(path, 1, "no column " + n);
    col.push_back(static_cast<size_t>(c));
  }
  std::vector<formats::ImuSample> out(t.rows.size());
  std::vector<double> v(names.size());
  for (size_t r = 0; r < t.rows.size(); ++r) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (!formats::ParseDouble(t.rows[r][col[c]], &v[c]) || !std::isfinite(v[c])) {
        throw formats::FormatError(path, t.lines[r], "bad number in " + names[c]);
      }
    }
    out[r].stamp = v[0];
    out[r].gyro = Eigen::Vector3d(v[1], v[2], v[3]);
    out[r].acc = Eigen::Vector3d(v[4], v[5], v[6]);
  }
  return out;
}

LidarFrame LoadFrame(const formats::IndexedFrame& f) {
  const formats::PointCloud c = formats::ReadPcd(f.path);
  const formats::ScalarField* t = c.Find("t");
  if (!t) {
    throw DataError(f.path + ": no per-point time field 't' (needed for motion compensation)");
  }
  const formats::ScalarField* in = c.Find("intensity");
  LidarFrame lf;
  lf.stamp = f.stamp;
  lf.xyz = c.xyz;
  lf.t.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) lf.t[i] = static_cast<float>(t->values[i]);
  if (in) {
    lf.intensity.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) lf.intensity[i] = static_cast<float>(in->values[i]);
  }
  return lf;
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const CoarseOptions&>(base);
  const std::string index_path = ctx.WorkPath("ingest/index.json");
  const formats::SessionIndex index = formats::ReadSessionIndex(index_path);
  ctx.AddInput(index_path);
  if (index.frames.empty()) throw DataError(index_path + ": the session has no LiDAR frames");
  formats::Diagnostics diag;
  const std::string yaml_path = ctx.WorkPath("ingest/session.yaml");
  const formats::SessionMeta meta =
      formats::SessionMetaFromYaml(YAML::LoadFile(yaml_path), yaml_path, &diag);
  if (!diag.ok()) throw DataError(diag.problems().front().ToString());
  ctx.AddInput(yaml_path);
  const Eigen::Isometry3d base_from_lidar =
      BaseFromLidar(meta.gimbal.base_from_yaw, meta.gimbal.yaw_from_pitch,
                    meta.gimbal.pitch_from_lidar, 0.0, 0.0);

  std::unique_ptr<Odometry> odo;
  std::vector<formats::StampedPose> external;
  if (o.mode == "external") {
    external = formats::ReadTum(o.external_trajectory);
    if (external.size() < 2) {
      throw DataError(o.external_trajectory + ": needs at least 2 poses");
    }
    ctx.AddInput(o.external_trajectory);
  } else {
    std::vector<formats::ImuSample> imu;
    if (o.mode == "lio") {
      imu = ReadImu(index.imu_csv);
      ctx.AddInput(index.imu_csv);
    }
    try {
      odo = std::make_unique<Odometry>(o, base_from_lidar, meta.imu.lidar_from_imu, imu);
    } catch (const DataError& e) {
      throw DataError(index.imu_csv + ": " + e.what());
    }
    if (o.mode == "lio") {
      ctx.log().info(
          "static init: {} IMU samples, gyro bias [{:.5f} {:.5f} {:.5f}] rad/s, |g| "
          "{:.4f} m/s^2",
          odo->init().samples, odo->init().gyro_bias.x(), odo->init().gyro_bias.y(),
          odo->init().gyro_bias.z(), odo->init().mean_acc.norm());
    }
  }

  OutputMap out_map(o.output_voxel_m);
  std::vector<formats::StampedPose> traj;
  std::vector<std::vector<std::string>> rows;
  Progress progress(&ctx.log(), "frames", index.frames.size());
  const auto t0 = std::chrono::steady_clock::now();
  int skipped = 0, degraded = 0;
  for (size_t k = 0; k < index.frames.size(); ++k) {
    const formats::IndexedFrame& f = index.frames[k];
    // The PCDs are hashed in W/ingest/manifest.json (index.json, an input, names them).
    const LidarFrame lf = LoadFrame(f);
    FrameResult r;
    if (odo) {
      try {
        r = odo->Process(lf);
      } catch (const DataError& e) {
        throw DataError(index.imu_csv + ": " + e.what() + " (frame " + f.path + ")");
      }
    } else {
      const double t_end = f.stamp + f.t_max;
      if (f.stamp + f.t_min < external.front().stamp || t_end > external.back().stamp) {
        ++skipped;  // documented: frames outside the external trajectory are left out
        progress.Tick();
        continue;
      }
      r = MapWithTrajectory(lf, o, base_from_lidar,
                            [&external](double s) { return InterpolateTrajectory(external, s); });
    }
    if (odo && r.iterations == 0 && k > 0) ++degraded;
    out_map.Add(r.map_points, r.intensity, static_cast<int>(traj.size()));
    traj.push_back({r.stamp, r.map_from_base});
    rows.push_back({std::to_string(traj.size() - 1), std::to_string(f.id),
                    formats::FormatFixed(r.stamp, 6), std::to_string(r.points_in),
                    std::to_string(r.points_used), std::to_string(r.matched),
                    std::to_string(r.iterations), r.converged ? "1" : "0",
                    formats::FormatFixed(r.rms_residual_m, 5), std::to_string(r.degenerate_dims)});
    progress.Tick();
  }
  progress.Done();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (traj.size() < 2) throw DataError("coarse: fewer than 2 frames could be processed");
  if (skipped > 0) ctx.log().warn("{} frame(s) outside the external trajectory left out", skipped);
  if (degraded > 0) {
    ctx.log().warn("{} frame(s) had too few plane matches and kept the prediction", degraded);
  }

  formats::WriteTum(ctx.StagePath("trajectory.tum"), traj);
  formats::WritePly(ctx.StagePath("map.ply"), out_map.ToCloud());
  formats::WriteCsv(ctx.StagePath("frames.csv"),
                    {"index", "frame_id", "stamp", "points", "points_used", "matched", "iterations",
                     "converged", "rms_residual_m", "degenerate_dims"},
                    rows);
  std::vector<Eigen::Vector3d> path;
  for (const auto& p : traj) path.push_back(p.pose.translation());
  formats::WriteFileAtomic(ctx.StagePath("topview.svg"),
                           TopViewSvg(out_map.points(), path, o.svg_cell_m));
  for (const char* f : {"trajectory.tum", "map.ply", "frames.csv", "topview.svg"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }

  auto& m = ctx.metrics();
  const double duration = traj.back().stamp - traj.front().stamp;
  m["mode"] = o.mode;
  m["frames"] = traj.size();
  m["frames_skipped"] = skipped;
  m["frames_without_update"] = degraded;
  m["map_points"] = out_map.size();
  m["duration_s"] = duration;
  m["processing_s"] = wall;
  m["realtime_factor"] = wall > 0 ? duration / wall : 0.0;
  ctx.log().info("{} frames over {:.1f} s in {:.2f} s ({:.1f}x real time), map {} points",
                 traj.size(), duration, wall, wall > 0 ? duration / wall : 0.0, out_map.size());
  const std::string truth_path = index.truth_dir + "/trajectory.tum";
  if (index.has_truth && fs::exists(truth_path)) {
    const auto truth = formats::ReadTum(truth_path);
    ctx.AddInput(truth_path);
    const TrajectoryErrors e = EvaluateTrajectory(traj, truth, o.rpe_distance_m);
    m["truth"] = {
        {"matched_poses", e.matched},         {"ate_rmse_m", e.ate_rmse_m},
        {"ate_max_m", e.ate_max_m},           {"ate_unaligned_rmse_m", e.ate_unaligned_rmse_m},
        {"rpe_distance_m", o.rpe_distance_m}, {"rpe_pairs", e.rpe_pairs},
        {"rpe_trans_pct", e.rpe_trans_pct},   {"rpe_trans_max_pct", e.rpe_trans_max_pct},
        {"rpe_rot_deg", e.rpe_rot_deg},       {"path_length_m", e.path_length_m}};
    // Flat copies of the two headline figures (what the report's checks read).
    m["ate_m"] = e.ate_rmse_m;
    m["rpe_pct"] = e.rpe_trans_pct;
    ctx.log().info("vs truth: ATE {:.4f} m (max {:.4f}), RPE {:.3f} % / {:.0f} m over {:.1f} m",
                   e.ate_rmse_m, e.ate_max_m, e.rpe_trans_pct, o.rpe_distance_m, e.path_length_m);
  }
}

}  // namespace

const StageDef& CoarseStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "coarse";
    d.info.summary = "LiDAR-inertial odometry of the mobile run: trajectory and coarse map";
    d.info.doc =
        "Reads W/ingest/ and runs a FAST-LIO2-style iterated error-state Kalman filter (IMU "
        "propagation, per-point motion compensation, point-to-plane updates against a voxel "
        "hash map) over the mobile run; mode lidar_only runs the same code without IMU and "
        "mode external maps with a given TUM trajectory. Writes W/coarse/: trajectory.tum "
        "(map_from_base, one pose per LiDAR frame at the frame's last point time), map.ply "
        "(voxel-downsampled, fields intensity and frame = row of trajectory.tum), frames.csv "
        "(per-frame diagnostics), topview.svg, and manifest.json (with ATE and RPE when the "
        "session has truth).";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<CoarseOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::coarse
