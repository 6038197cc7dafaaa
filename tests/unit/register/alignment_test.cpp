// register's closed-form parts: Umeyama, residual statistics, quantiles, voxel downsampling.
#include <gtest/gtest.h>

#include <random>

#include "stages/common/geometry.h"
#include "stages/register/register.h"

namespace hm::reg {
namespace {

TEST(Umeyama, RecoversAKnownTransformFromNoisyPairs) {
  const Isometry3d truth =
      MakeIsometry(Eigen::Vector3d(0.01, -0.02, 2.5), Eigen::Vector3d(-8, 27, 3));
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 0.001);
  Points map, tls;
  for (const auto& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 0, 0.5),
                        Eigen::Vector3d(0, 7, 2.5), Eigen::Vector3d(4, 6, 0)}) {
    map.push_back(p);
    tls.push_back(truth * p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  const Isometry3d T = UmeyamaRigid(map, tls);
  EXPECT_LT(TranslationDistance(T, truth), 0.003);
  EXPECT_LT(RotationAngle(T, truth), 0.001);
}

TEST(Umeyama, RejectsTooFewOrCollinearPairs) {
  Points a = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(UmeyamaRigid(a, a), DataError);
  a.push_back({2, 0, 0});
  EXPECT_THROW(UmeyamaRigid(a, a), DataError);
}

TEST(Residuals, StatisticsOverTheOverlappingPointsOnly) {
  const ResidualStats r = Residuals({0.001, 0.002, 0.003, 0.004, 5.0}, 0.1);
  EXPECT_EQ(r.points, 5u);
  EXPECT_EQ(r.overlapping, 4u);
  EXPECT_DOUBLE_EQ(r.overlap, 0.8);
  EXPECT_NEAR(r.mean_m, 0.0025, 1e-12);
  EXPECT_NEAR(r.median_m, 0.0025, 1e-12);
  EXPECT_NEAR(r.rmse_m, std::sqrt(30e-6 / 4), 1e-12);
  EXPECT_NEAR(r.max_m, 0.004, 1e-12);
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2}, 0.25), 1.5);
}

TEST(NearestDistances, FarAwayCoordinatesKeepMicrometres) {
  // A grid 10 km from the origin: float would quantize to ~1 mm there.
  Points target;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) target.push_back({1e4 + 0.1 * i, 2e4 + 0.1 * j, 50});
  }
  const Points source = {{1e4 + 0.5, 2e4 + 0.5, 50.000123}};
  const auto d = NearestDistances(target, source, 1);
  EXPECT_NEAR(d[0], 0.000123, 1e-7);
}

TEST(Downsample, OneCentroidPerVoxel) {
  const Points p = {{0.01, 0.01, 0.01}, {0.03, 0.03, 0.03}, {0.51, 0.01, 0.01}};
  const Points d = Downsample(p, 0.1);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0].x(), 0.02, 1e-12);
  EXPECT_NEAR(d[1].x(), 0.51, 1e-12);
}

}  // namespace
}  // namespace hm::reg
