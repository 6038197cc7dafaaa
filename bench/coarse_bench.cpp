// coarse_bench: LiDAR-inertial odometry (mode lio) beside the LiDAR-only baseline of the same
// code (mode lidar_only) on one data set, with accuracy against truth and speed.
//   coarse_bench --work W [--set key=value]...   W holds W/ingest/ of a simulated session
//   coarse_bench --synthetic [--set ...]         the unit tests' synthetic room (no session)
// Prints one table row per mode: frames, duration, wall time, real-time factor, ATE, RPE.
#include <sys/resource.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "formats/csv.h"
#include "formats/pcd.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "stages/coarse/coarse.h"
#include "stages/coarse/evaluation.h"
#include "stages/coarse/odometry.h"
#include "stages/common/geometry.h"
#include "tests/unit/coarse/synthetic.h"

namespace hm::coarse {
namespace {

struct Data {
  std::vector<LidarFrame> frames;
  std::vector<formats::ImuSample> imu;
  std::vector<formats::StampedPose> truth;
  Eigen::Isometry3d base_from_lidar, lidar_from_imu;
};

Data LoadWork(const std::string& work) {
  Data d;
  const auto index = formats::ReadSessionIndex(work + "/ingest/index.json");
  formats::Diagnostics diag;
  const auto meta = formats::SessionMetaFromYaml(YAML::LoadFile(work + "/ingest/session.yaml"),
                                                 "session.yaml", &diag);
  d.base_from_lidar = BaseFromLidar(meta.gimbal.base_from_yaw, meta.gimbal.yaw_from_pitch,
                                    meta.gimbal.pitch_from_lidar, 0, 0);
  d.lidar_from_imu = meta.imu.lidar_from_imu;
  const auto imu = formats::ReadCsv(index.imu_csv);
  for (const auto& row : imu.rows) {
    std::vector<double> v(7);
    for (size_t c = 0; c < 7; ++c) formats::ParseDouble(row[c], &v[c]);
    formats::ImuSample s;
    s.stamp = v[0];
    s.gyro = Eigen::Vector3d(v[1], v[2], v[3]);
    s.acc = Eigen::Vector3d(v[4], v[5], v[6]);
    d.imu.push_back(s);
  }
  for (const auto& f : index.frames) {
    const auto c = formats::ReadPcd(f.path);
    LidarFrame lf;
    lf.stamp = f.stamp;
    lf.xyz = c.xyz;
    for (double t : c.Find("t")->values) lf.t.push_back(static_cast<float>(t));
    if (const auto* in = c.Find("intensity")) {
      for (double v : in->values) lf.intensity.push_back(static_cast<float>(v));
    }
    d.frames.push_back(std::move(lf));
  }
  d.truth = formats::ReadTum(index.truth_dir + "/trajectory.tum");
  return d;
}

// User + system CPU time of this process [s] (load-independent, unlike wall time).
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The 1-minute load average (the machine is shared: wall times depend on it).
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a;
  in >> a;
  return a.empty() ? "?" : a;
}

int Main(int argc, char** argv) {
  std::string work;
  std::vector<std::string> sets;
  bool synthetic = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--work" && i + 1 < argc) {
      work = argv[++i];
    } else if (a == "--set" && i + 1 < argc) {
      sets.push_back(argv[++i]);
    } else if (a == "--synthetic") {
      synthetic = true;
    } else {
      std::cerr << "usage: coarse_bench (--work W | --synthetic) [--set key=value]...\n";
      return 2;
    }
  }
  if (work.empty() == !synthetic) {
    std::cerr << "usage: coarse_bench (--work W | --synthetic) [--set key=value]...\n";
    return 2;
  }
  Data d;
  if (synthetic) {
    test::SyntheticRunOptions so;
    so.duration_s = 40;
    so.points_per_frame = 20000;  // Mid-360: 200 000 points/s
    const test::SyntheticRun run = test::MakeSyntheticRun(so);
    d.frames = run.frames;
    d.imu = run.imu;
    d.truth = run.truth;
    d.base_from_lidar = run.base_from_lidar;
    d.lidar_from_imu = run.lidar_from_imu;
  } else {
    d = LoadWork(work);
  }
  size_t points = 0;
  for (const auto& f : d.frames) points += f.xyz.size();
  std::printf("data: %s, %zu frames, %.0f points/frame; load average %s\n",
              synthetic ? "synthetic" : work.c_str(), d.frames.size(),
              double(points) / d.frames.size(), LoadAverage().c_str());
  std::printf(
      "| mode | frames | duration s | wall s | CPU s | x real time (wall) | ATE m | "
      "RPE %%/10m | RPE deg/10m |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string mode : {"lio", "lidar_only"}) {
    std::vector<std::string> s = sets;
    s.push_back("mode=" + mode);
    const auto o = DefaultOptions<CoarseOptions>("coarse", s);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = CpuSeconds();
    Odometry odo(o, d.base_from_lidar, d.lidar_from_imu, d.imu);
    std::vector<formats::StampedPose> traj;
    for (const auto& f : d.frames) {
      const FrameResult r = odo.Process(f);
      traj.push_back({r.stamp, r.map_from_base});
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = CpuSeconds() - c0;
    const double dur = traj.back().stamp - traj.front().stamp;
    std::printf("(mode %s: %d threads, load average %s)\n", mode.c_str(), o.num_threads,
                LoadAverage().c_str());
    const TrajectoryErrors e = EvaluateTrajectory(traj, d.truth, o.rpe_distance_m);
    std::printf("| %s | %zu | %.1f | %.2f | %.2f | %.1f | %.4f | %.3f | %.3f |\n", mode.c_str(),
                traj.size(), dur, wall, cpu, dur / wall, e.ate_rmse_m, e.rpe_trans_pct,
                e.rpe_rot_deg);
  }
  return 0;
}

}  // namespace
}  // namespace hm::coarse

int main(int argc, char** argv) {
  try {
    return hm::coarse::Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "coarse_bench: " << e.what() << "\n";
    return 1;
  }
}
