#include "stages/coarse/voxel_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "stages/coarse/coarse.h"
#include "stages/coarse/evaluation.h"
#include "stages/coarse/ieskf.h"
#include "stages/common/geometry.h"

namespace hm::coarse {
namespace {

TEST(VoxelMap, NearestMatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  VoxelMap map(0.5, 1000, 0.0);
  ASSERT_EQ(map.Insert(pts, Eigen::Vector3d(0, 0, 10)), pts.size());
  std::vector<const MapPoint*> out;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    std::vector<double> d2;
    for (const auto& p : pts) {
      if ((p - x).norm() <= 0.5) d2.push_back((p - x).squaredNorm());
    }
    std::sort(d2.begin(), d2.end());
    const int n = map.Nearest(x, 5, 0.5, &out);
    ASSERT_EQ(n, static_cast<int>(std::min<size_t>(5, d2.size())));
    for (int i = 0; i < n; ++i) EXPECT_DOUBLE_EQ((out[i]->p - x).squaredNorm(), d2[i]);
  }
}

TEST(VoxelMap, BoundsDensityAndMemory) {
  VoxelMap map(1.0, 4, 0.2);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 100; ++i) pts.emplace_back(0.5 + 0.001 * i, 0.5, 0.5);  // one voxel
  const Eigen::Vector3d s(0, 0, 5);
  EXPECT_EQ(map.Insert(pts, s), 1u);  // all within 0.2 m of the first
  EXPECT_EQ(map.Insert({{0.1, 0.1, 0.1}, {0.9, 0.1, 0.1}, {0.1, 0.9, 0.1}, {0.9, 0.9, 0.9}}, s),
            3u);
  EXPECT_EQ(map.points(), 4u);
  map.Insert({{50.5, 0.5, 0.5}, {-50.5, 0.5, 0.5}}, s);
  EXPECT_EQ(map.voxels(), 3u);
  map.RemoveFar(Eigen::Vector3d(50, 0, 0), 10);
  EXPECT_EQ(map.voxels(), 1u);
  EXPECT_EQ(map.points(), 1u);
}

TEST(VoxelMap, DownsampleKeepsOnePointPerVoxelInInputOrder) {
  // Voxel (0, 0, 0) holds four points, centroid (0.285, 0.28, 0.2825); point 1 is nearest the
  // voxel centre (0.25, 0.25, 0.25), point 3 nearest the centroid.
  std::vector<Eigen::Vector3d> pts = {
      {0.1, 0.1, 0.1}, {0.26, 0.24, 0.25}, {1.2, 0, 0}, {0.3, 0.3, 0.3}, {0.48, 0.48, 0.48}};
  const auto kept = VoxelDownsample(pts, 0.5);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], 2u);
  EXPECT_EQ(kept[1], 3u);
}

// A noisy horizontal surface 7.4 cm above the centres of its voxels, the ceiling of the
// simulated rooms in the IMU frame (3 m − 0.676 m = 2.324 m; voxel 0.5 m). Keeping the point
// nearest each centre kept those whose noise moved them down: −9.1 mm here (σ 1 cm); the coarse
// stage read that as the robot being higher (+14 mm in z on demo seed 1, +12 mm on tiny seed 7).
TEST(VoxelMap, DownsampleDoesNotSelectOnTheNoiseAlongANormal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 10);
  std::normal_distribution<double> noise(0, 0.01);
  const double height = 2.324;
  std::vector<Eigen::Vector3d> pts(40000);  // ≈ 100 points per 0.5 m voxel
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), height + noise(rng));
  const auto kept = VoxelDownsample(pts, 0.5);
  ASSERT_GT(kept.size(), 390u);
  double mean = 0;
  for (size_t i : kept) mean += pts[i].z() - height;
  mean /= static_cast<double>(kept.size());
  // Standard error of the mean of ≈ 400 kept points: 0.5 mm.
  EXPECT_LT(std::abs(mean), 0.0015) << "kept points are biased along the normal by " << mean;
}

// Map points seen from straight below (a ceiling seen from the floor).
std::vector<MapPoint> SeenFromBelow(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<MapPoint> out;
  for (const auto& p : pts) out.push_back({p, -Eigen::Vector3f::UnitZ()});
  return out;
}

std::vector<const MapPoint*> Pointers(const std::vector<MapPoint>& pts) {
  std::vector<const MapPoint*> out;
  for (const auto& p : pts) out.push_back(&p);
  return out;
}

TEST(FitPlane, FitsAndRejects) {
  std::vector<MapPoint> pts =
      SeenFromBelow({{0, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 1, 2}, {0.5, 0.5, 2}});
  Eigen::Vector3d n;
  double d;
  ASSERT_TRUE(FitPlane(Pointers(pts), 0.01, 0.01, &n, &d));
  EXPECT_NEAR(n.z(), -1.0, 1e-9);  // towards the side the points were seen from
  EXPECT_NEAR(n.dot(Eigen::Vector3d(3, 4, 2)) + d, 0.0, 1e-9);
  pts[4].p.z() = 2.3;
  EXPECT_FALSE(FitPlane(Pointers(pts), 0.1, 1.0, &n, &d));  // a neighbour 0.24 m off the plane
  pts[4].p.z() = 2.04;  // within 0.05 m of a tilted fit, but not flat
  EXPECT_TRUE(FitPlane(Pointers(pts), 0.05, 1.0, &n, &d));
  EXPECT_FALSE(FitPlane(Pointers(pts), 0.05, 0.001, &n, &d));
}

TEST(VoxelMap, KeepsTheDirectionEachPointWasSeenFrom) {
  VoxelMap map(1.0, 20, 0.0);
  map.Insert({{2, 0, 0}, {2, 0.3, 0}}, Eigen::Vector3d(0, 0, 0));
  std::vector<const MapPoint*> out;
  ASSERT_EQ(map.Nearest(Eigen::Vector3d(2, 0, 0), 2, 0.5, &out), 2);
  EXPECT_NEAR((out[0]->view.cast<double>() - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(out[1]->view.norm(), 1.0f, 1e-6f);
}

// A thin wall: its far face (x = 2.06, mapped from a room beyond it) and a scan of its near
// face (x = 2.0) seen from the origin. 6 cm apart, the faces are within every residual gate;
// only the side the map points were seen from tells them apart.
TEST(Ieskf, DoesNotMatchTheBackFaceOfAWall) {
  const auto o = DefaultOptions<CoarseOptions>("coarse");
  std::vector<Eigen::Vector3d> far_face, near_face, scan;
  for (double y = -1.5; y <= 1.5; y += 0.1) {
    for (double z = -0.5; z <= 1.5; z += 0.1) {
      far_face.emplace_back(2.06, y, z);
      near_face.emplace_back(2.0, y, z);
      scan.emplace_back(2.0, y + 0.05, z + 0.05);
    }
  }
  NavState x0;
  Matrix18d P = Matrix18d::Identity() * 1e-2;
  // Seen from beyond the wall: no plane for the scan's points of the near face.
  VoxelMap behind(o.map_voxel_m, o.map_max_points_per_voxel, 0.0);
  behind.Insert(far_face, Eigen::Vector3d(4, 0, 0.5));
  Ieskf f;
  f.Reset(x0, P);
  const UpdateStats st = f.Update(scan, Eigen::Vector3d::Zero(), behind, o);
  EXPECT_EQ(st.matched, 0);
  EXPECT_LT(std::abs(f.state().p.x()), 1e-9) << "pulled onto the wall's far face";
  // The same scan against the near face seen from this side matches every wall point.
  VoxelMap front(o.map_voxel_m, o.map_max_points_per_voxel, 0.0);
  front.Insert(near_face, Eigen::Vector3d(0, 0, 0.5));
  f.Reset(x0, P);
  EXPECT_GT(f.Update(scan, Eigen::Vector3d::Zero(), front, o).matched,
            static_cast<int>(near_face.size()) / 2);
  EXPECT_LT(std::abs(f.state().p.x()), 0.005);
}

TEST(StaticInit, RecoversGyroBiasAndGravity) {
  auto o = DefaultOptions<CoarseOptions>("coarse");
  std::mt19937 rng(5);
  std::normal_distribution<double> nrm(0, 1);
  std::vector<formats::ImuSample> imu;
  const Eigen::Vector3d bias(0.004, -0.003, 0.002);
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.1, -0.05, 0.3));  // tilted IMU
  for (int i = 0; i < 400; ++i) {
    formats::ImuSample s;
    s.stamp = 0.005 * i;
    s.gyro = bias + 0.02 * Eigen::Vector3d(nrm(rng), nrm(rng), nrm(rng));
    s.acc = R.transpose() * Eigen::Vector3d(0, 0, 9.80665) +
            0.15 * Eigen::Vector3d(nrm(rng), nrm(rng), nrm(rng));
    imu.push_back(s);
  }
  const ImuInit init = StaticInit(imu, o);
  EXPECT_GT(init.samples, 150);
  EXPECT_LT((init.gyro_bias - bias).norm(), 0.004);
  const Eigen::Vector3d up = R * init.mean_acc.normalized();
  EXPECT_GT(up.z(), std::cos(0.003));
  // Too few samples, and motion in the window, are data errors.
  std::vector<formats::ImuSample> few(imu.begin(), imu.begin() + 10);
  EXPECT_THROW(StaticInit(few, o), DataError);
  for (size_t i = 0; i < imu.size(); i += 2) imu[i].gyro.z() += 0.5;
  EXPECT_THROW(StaticInit(imu, o), DataError);
  EXPECT_THROW(StaticInit({}, o), DataError);
}

TEST(Evaluation, AteIsZeroUnderARigidMotionAndRpeSeesScale) {
  std::vector<formats::StampedPose> truth, est, scaled;
  const Eigen::Isometry3d G =
      MakeIsometry(Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(5, -2, 1));
  for (int i = 0; i < 300; ++i) {
    const double t = 0.1 * i;
    Eigen::Isometry3d T =
        MakeIsometry(Eigen::Vector3d(0, 0, 0.05 * t),
                     Eigen::Vector3d(t, 0.5 * t, 0.1 * t));  // straight: chord = path
    truth.push_back({t, T});
    est.push_back({t, G * T});
    Eigen::Isometry3d S = T;
    S.translation() *= 1.01;
    scaled.push_back({t, S});
  }
  const TrajectoryErrors e = EvaluateTrajectory(est, truth, 10);
  EXPECT_LT(e.ate_rmse_m, 1e-9);
  EXPECT_LT(e.rpe_trans_pct, 1e-6);
  EXPECT_GT(e.rpe_pairs, 100);
  const TrajectoryErrors s = EvaluateTrajectory(scaled, truth, 10);
  EXPECT_NEAR(s.rpe_trans_pct, 1.0, 0.05);
}

}  // namespace
}  // namespace hm::coarse
