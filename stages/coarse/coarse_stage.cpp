// The coarse stage adapter: reads W/ingest/ (index, session.yaml, imu.csv, the PCDs), runs the
// odometry (or maps with an external trajectory) and writes W/coarse/.
#include <chrono>
#include <memory>

#include "stages/coarse/coarse.h"
#include "stages/coarse/evaluation.h"
#include "stages/coarse/inputs.h"
#include "stages/coarse/odometry.h"
#include "stages/coarse/outputs.h"

namespace hm::coarse {
namespace {

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const CoarseOptions&>(base);
  const CoarseInputs in = ReadCoarseInputs(o, ctx);
  const formats::SessionIndex& index = in.index;
  std::unique_ptr<Odometry> odo;
  if (o.mode != "external") {
    try {
      odo = std::make_unique<Odometry>(o, in.base_from_lidar, in.lidar_from_imu, in.imu);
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
  const auto& external = in.external;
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
      r = MapWithTrajectory(lf, o, in.base_from_lidar,
                            [&external](double s) { return InterpolateTrajectory(external, s); });
    }
    if (odo && r.iterations == 0 && k > 0) ++degraded;
    out_map.Add(r.map_points, r.intensity, static_cast<int>(traj.size()));
    traj.push_back({r.stamp, r.map_from_base});
    rows.push_back(FramesCsvRow(r, f.id, traj.size() - 1));
    progress.Tick();
  }
  progress.Done();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (traj.size() < 2) throw DataError("coarse: fewer than 2 frames could be processed");
  if (skipped > 0) ctx.log().warn("{} frame(s) outside the external trajectory left out", skipped);
  if (degraded > 0) {
    ctx.log().warn("{} frame(s) had too few plane matches and kept the prediction", degraded);
  }
  WriteOutputs(traj, out_map, rows, o.svg_cell_m, ctx);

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
  TruthMetrics(index, traj, o.rpe_distance_m, ctx);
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
