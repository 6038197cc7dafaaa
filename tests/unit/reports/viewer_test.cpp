// The 3D view's data pieces: the even voxel subset and the map → CRS polynomial fit.
#include "reports/viewer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

namespace hm::reports {
namespace {

std::vector<Eigen::Vector3d> Plane(int n, double side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, side);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng), 0.5);
  return p;
}

TEST(VoxelSubset, OnePointPerVoxelNearestItsCentre) {
  // 40 000 points on 1 m²: with 5 cm voxels, 400 voxels, each keeps the point nearest its middle.
  const auto p = Plane(40000, 1.0, 1);
  double v = 0;
  const auto idx = VoxelSubset(p, 0.05, 100000, &v);
  EXPECT_DOUBLE_EQ(v, 0.05);
  EXPECT_EQ(idx.size(), 400u);
  std::set<std::pair<int, int>> cells;
  for (size_t i : idx) {
    const int cx = int(std::floor(p[i].x() / 0.05)), cy = int(std::floor(p[i].y() / 0.05));
    EXPECT_TRUE(cells.insert({cx, cy}).second) << "two points in one voxel";
    // ~100 points per voxel: the nearest to the middle is well within a quarter voxel.
    EXPECT_LT(std::hypot(p[i].x() - (cx + 0.5) * 0.05, p[i].y() - (cy + 0.5) * 0.05), 0.0125);
  }
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
}

TEST(VoxelSubset, GrowsTheVoxelUntilTheBudgetHoldsWithEvenDensity) {
  // Half the plane 10× denser than the other: a stride would keep that ratio, voxels do not.
  auto p = Plane(20000, 2.0, 2);
  for (const auto& q : Plane(180000, 1.0, 3)) p.push_back(q);
  double v = 0;
  const auto idx = VoxelSubset(p, 0.001, 5000, &v);
  EXPECT_LE(idx.size(), 5000u);
  EXPECT_GT(idx.size(), 2500u);  // the budget is used, not undershot by far
  EXPECT_GT(v, 0.001);
  size_t dense = 0, sparse = 0;  // the [0,1]² quarter against the other three quarters
  for (size_t i : idx) (p[i].x() < 1 && p[i].y() < 1 ? dense : sparse)++;
  EXPECT_NEAR(double(sparse) / double(dense), 3.0, 0.5);
}

TEST(CrsFit, ReproducesAQuadraticTransformAndMeasuresWhatItMisses) {
  std::vector<Eigen::Vector3d> map, crs, crs_cubic;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-60, 60);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) / 20);
    map.push_back(p);
    // The Earth's bend: a height drop of d²/2R (R = 6371 km), plus a UTM-like offset.
    Eigen::Vector3d q = R * p * 0.9996 + Eigen::Vector3d(812345.678, 2471234.5, 25);
    q.z() -= (p.x() * p.x() + p.y() * p.y()) / (2 * 6371000.0);
    crs.push_back(q);
    crs_cubic.push_back(q + Eigen::Vector3d(1e-8 * p.x() * p.x() * p.x(), 0, 0));
  }
  const CrsFit f = FitCrs(map, crs);
  EXPECT_LT(f.max_error_m, 1e-6);
  for (size_t i = 0; i < map.size(); i += 97) EXPECT_LT((f.Apply(map[i]) - crs[i]).norm(), 1e-6);
  // A term the quadratic cannot hold shows in max_error_m (60³ · 1e-8 ≈ 2 mm at the edge).
  const CrsFit g = FitCrs(map, crs_cubic);
  EXPECT_GT(g.max_error_m, 2e-4);
  EXPECT_LT(g.max_error_m, 3e-3);
}

TEST(CrsFit, ExactOnASmallRoomToo) {
  // A 6 × 4 m room: the terms must be scaled to the map, not to a fixed length, or the
  // quadratic terms are nearly collinear and the fit misses by a fraction of a millimetre.
  std::vector<Eigen::Vector3d> map, crs;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto add = [&](const Eigen::Vector3d& p) {
    map.push_back(p);
    crs.push_back(R * p + Eigen::Vector3d(812000.5, 2471000.25, 25));
  };
  for (int i = 0; i <= 300; ++i) {  // a floor and a wall, every 2 cm
    for (int j = 0; j <= 200; ++j) add({0.02 * i, 0.02 * j, 0});
    for (int k = 1; k <= 100; ++k) add({0.02 * i, 4, 0.02 * k});
  }
  EXPECT_LT(FitCrs(map, crs).max_error_m, 1e-7);
}

}  // namespace
}  // namespace hm::reports
