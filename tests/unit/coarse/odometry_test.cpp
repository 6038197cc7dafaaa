// Odometry accuracy on the synthetic run, the LiDAR-only baseline, external trajectory mode
// and undistortion.
#include "stages/coarse/odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "stages/coarse/coarse.h"
#include "stages/coarse/evaluation.h"
#include "stages/common/geometry.h"
#include "tests/unit/coarse/synthetic.h"

namespace hm::coarse {
namespace {

struct RunOut {
  std::vector<formats::StampedPose> traj;
  std::vector<FrameResult> results;
};

RunOut RunOdometry(const test::SyntheticRun& run, const CoarseOptions& o) {
  Odometry odo(o, run.base_from_lidar, run.lidar_from_imu, run.imu);
  RunOut out;
  for (const auto& f : run.frames) {
    FrameResult r = odo.Process(f);
    out.traj.push_back({r.stamp, r.map_from_base});
    r.map_points.clear();
    out.results.push_back(std::move(r));
  }
  return out;
}

TEST(Undistort, RecoversPointsSeenFromAMovingSensor) {
  // Constant body rate and velocity: the motion samples are exact for this motion.
  MotionSample s;
  s.t = 0;
  s.w = Eigen::Vector3d(0.1, -0.2, 0.8);
  s.v = Eigen::Vector3d(1.5, 0.3, 0);
  const std::vector<MotionSample> motion = {s};
  const Eigen::Isometry3d imu_from_lidar =
      MakeIsometry(Eigen::Vector3d(0.01, 0, 0.02), Eigen::Vector3d(-0.01, 0.02, 0.04));
  const Eigen::Isometry3d end = PoseAt(motion, 0.1);
  std::vector<Eigen::Vector3d> world, pts;
  std::vector<double> times;
  for (int i = 0; i < 50; ++i) {
    const double tau = 0.002 * i;
    const Eigen::Vector3d X(5 + 0.1 * i, -3 + 0.2 * i, 1.0 + 0.01 * i);
    world.push_back(X);
    times.push_back(tau);
    pts.push_back((PoseAt(motion, tau) * imu_from_lidar).inverse() * X);
  }
  const auto body = Undistort(pts, times, motion, imu_from_lidar, end);
  double distorted_err = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_LT((end * body[i] - world[i]).norm(), 1e-9) << i;
    distorted_err = std::max(distorted_err, ((end * imu_from_lidar) * pts[i] - world[i]).norm());
  }
  EXPECT_GT(distorted_err, 0.1) << "the test motion must distort the points";
}

TEST(Odometry, LioIsAccurateOnTheSyntheticRoom) {
  const test::SyntheticRun run = test::MakeSyntheticRun({});
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  const RunOut out = RunOdometry(run, o);
  const TrajectoryErrors e = EvaluateTrajectory(out.traj, run.truth, 10.0);
  EXPECT_GT(e.path_length_m, 25.0);
  EXPECT_LT(e.ate_rmse_m, 0.01);
  EXPECT_LT(e.rpe_trans_pct, 0.2);
  int converged = 0;
  for (const auto& r : out.results) converged += r.converged ? 1 : 0;
  EXPECT_GT(converged, static_cast<int>(out.results.size()) * 9 / 10);
  std::cout << "LIO synthetic: ATE " << e.ate_rmse_m << " m, RPE " << e.rpe_trans_pct
            << " %/10 m over " << e.path_length_m << " m\n";
  // The map frame is gravity-aligned: the base's tilt matches the truth's up to what a static
  // start cannot separate from the accelerometer bias (|ba_xy| / g), plus 2 mrad.
  const test::SyntheticRunOptions so;
  const double tilt_bound = so.acc_bias.head<2>().norm() / 9.80665 + 0.002;
  for (size_t i = 0; i < out.traj.size(); i += 20) {
    const Eigen::Vector3d z_est = out.traj[i].pose.linear().transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_true =
        InterpolateTrajectory(run.truth, out.traj[i].stamp).linear().transpose() *
        Eigen::Vector3d::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, z_est.dot(z_true))), tilt_bound) << "frame " << i;
  }
}

TEST(Odometry, DeterministicForAnyThreadCount) {
  test::SyntheticRunOptions so;
  so.duration_s = 6;
  const test::SyntheticRun run = test::MakeSyntheticRun(so);
  const RunOut a = RunOdometry(run, DefaultOptions<CoarseOptions>("coarse", {"num_threads=1"}));
  const RunOut b = RunOdometry(run, DefaultOptions<CoarseOptions>("coarse", {"num_threads=3"}));
  ASSERT_EQ(a.traj.size(), b.traj.size());
  for (size_t i = 0; i < a.traj.size(); ++i) {
    EXPECT_TRUE(a.traj[i].pose.matrix() == b.traj[i].pose.matrix()) << i;
  }
}

TEST(Odometry, UndistortionMatters) {
  // A faster run: without motion compensation (t forced to the frame end) LIO gets worse.
  test::SyntheticRunOptions so;
  so.speed_scale = 1.5;
  so.duration_s = 14;
  test::SyntheticRun run = test::MakeSyntheticRun(so);
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  const double good = EvaluateTrajectory(RunOdometry(run, o).traj, run.truth, 10).ate_rmse_m;
  for (auto& f : run.frames) {
    for (auto& t : f.t) t = 0.1f;
  }
  const double bad = EvaluateTrajectory(RunOdometry(run, o).traj, run.truth, 10).ate_rmse_m;
  std::cout << "ATE with motion compensation " << good << " m, without " << bad << " m\n";
  EXPECT_LT(good, 0.01);
  EXPECT_GT(bad, 5 * good);
}

TEST(Odometry, LidarOnlyBaselineTracks) {
  const test::SyntheticRun run = test::MakeSyntheticRun({});
  const auto o = DefaultOptions<CoarseOptions>("coarse", {"mode=lidar_only"});
  const RunOut out = RunOdometry(run, o);
  const TrajectoryErrors e = EvaluateTrajectory(out.traj, run.truth, 10.0);
  std::cout << "LiDAR-only synthetic: ATE " << e.ate_rmse_m << " m, RPE " << e.rpe_trans_pct
            << " %/10 m\n";
  EXPECT_LT(e.ate_rmse_m, 0.03);
  EXPECT_LT(e.rpe_trans_pct, 0.5);
}

TEST(Odometry, CorridorIsBridgedByTheImu) {
  // Beyond 12 m range nothing ends the corridor: its axis is unobservable to the LiDAR. The
  // speed varies, so the LiDAR-only constant-velocity prior cannot bridge it either.
  test::SyntheticRunOptions so;
  so.corridor = true;
  so.duration_s = 22;
  const test::SyntheticRun run = test::MakeSyntheticRun(so);
  const std::vector<std::string> sets = {"max_range_m=12"};
  auto lio = DefaultOptions<CoarseOptions>("coarse", sets);
  auto sets_lo = sets;
  sets_lo.push_back("mode=lidar_only");
  auto lo = DefaultOptions<CoarseOptions>("coarse", sets_lo);
  const TrajectoryErrors e = EvaluateTrajectory(RunOdometry(run, lio).traj, run.truth, 10.0);
  const TrajectoryErrors b = EvaluateTrajectory(RunOdometry(run, lo).traj, run.truth, 10.0);
  std::cout << "corridor over " << e.path_length_m << " m: LIO ATE " << e.ate_rmse_m
            << " m, LiDAR-only ATE " << b.ate_rmse_m << " m\n";
  EXPECT_GT(e.path_length_m, 15.0);
  // Along the axis LIO dead-reckons on the IMU for ~18 s (measured 0.37 m; 0.19 m before the
  // plane side check, which drops a few grazing matches: 0.5·Δb_a·t² over 18 s is 0.2 m for an
  // accelerometer bias estimate 1 mm/s² off); the LiDAR-only baseline has nothing but its
  // constant-velocity guess (measured 6.1 m).
  EXPECT_LT(e.ate_rmse_m, 0.4);
  EXPECT_GT(b.ate_rmse_m, 5 * e.ate_rmse_m);
}

TEST(Odometry, ExternalTrajectoryBuildsAConsistentMap) {
  test::SyntheticRunOptions so;
  so.duration_s = 6;
  const test::SyntheticRun run = test::MakeSyntheticRun(so);
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  double sum = 0;
  size_t n = 0;
  for (const auto& f : run.frames) {
    const FrameResult r = MapWithTrajectory(
        f, o, run.base_from_lidar, [&](double s) { return InterpolateTrajectory(run.truth, s); });
    for (const auto& p : r.map_points) {
      sum += std::pow(run.scene.SurfaceDistance(p), 2);
      ++n;
    }
    EXPECT_NEAR(r.stamp, f.stamp + 0.1, 1e-6);
  }
  ASSERT_GT(n, 10000u);
  // Range noise is 1 cm; the interpolated 200 Hz truth adds nothing visible.
  EXPECT_LT(std::sqrt(sum / n), 0.015);
}

TEST(Odometry, ImuThatEndsEarlyIsADataError) {
  test::SyntheticRunOptions so;
  so.duration_s = 4;
  test::SyntheticRun run = test::MakeSyntheticRun(so);
  run.imu.resize(run.imu.size() / 2);
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  Odometry odo(o, run.base_from_lidar, run.lidar_from_imu, run.imu);
  EXPECT_THROW(
      {
        for (const auto& f : run.frames) odo.Process(f);
      },
      DataError);
}

TEST(Odometry, GapInTheImuIsADataError) {
  test::SyntheticRunOptions so;
  so.duration_s = 5;
  test::SyntheticRun run = test::MakeSyntheticRun(so);
  // 0.3 s without IMU in the middle of the run (after the static window).
  const double t0 = run.imu.front().stamp + 3.0;
  std::vector<formats::ImuSample> imu;
  for (const auto& s : run.imu) {
    if (s.stamp < t0 || s.stamp > t0 + 0.3) imu.push_back(s);
  }
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  Odometry odo(o, run.base_from_lidar, run.lidar_from_imu, imu);
  try {
    for (const auto& f : run.frames) odo.Process(f);
    FAIL() << "a 0.3 s IMU gap was bridged silently";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("gap"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hm::coarse
