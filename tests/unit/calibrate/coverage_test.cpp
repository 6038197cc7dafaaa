// The ring coverage (coverage.h): LiDAR edge points over the upper half of the ring's θ range
// cover the upper bands only, in the right share of the ring's pixel area.
#include "stages/calibrate/coverage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stages/common/camera_model.h"

namespace hm::calibrate {
namespace {

formats::Calibration Camera() {
  formats::Calibration c;
  c.image.rows = 256;
  c.image.cols = 306;
  c.intrinsics.u0 = 127.5;
  c.intrinsics.v0 = 152.5;
  c.intrinsics.a = {-230 / 8.0, 520 / 8.0, 10 / 8.0};
  const RingCamera cam(c.intrinsics);
  c.image.ring_min_px = cam.Radius(58 * M_PI / 180);
  c.image.ring_max_px = cam.Radius(122 * M_PI / 180);
  return c;  // camera_from_lidar = identity
}

Eigen::Vector3d Ray(double elevation_deg, double azimuth_deg) {
  const double e = elevation_deg * M_PI / 180, a = azimuth_deg * M_PI / 180;
  return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

TEST(Coverage, UpperHalfOfTheRingCoversItsShareOfTheArea) {
  const formats::Calibration cal = Camera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> elev(0.5, 31.5), az(-180, 180);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 4000; ++i) points.push_back(3.0 * Ray(elev(rng), az(rng)));
  // Two views, the second the first turned 90° about the optical axis: the same band.
  Eigen::Isometry3d turned = Eigen::Isometry3d::Identity();
  turned.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const RingCoverage c =
      ComputeCoverage({Eigen::Isometry3d::Identity(), turned}, points, {}, cal, {8, 16, 5});
  EXPECT_NEAR(c.theta_min_deg, 58, 1e-6);
  EXPECT_NEAR(c.theta_max_deg, 122, 1e-6);
  const RingCamera cam(cal.intrinsics);
  auto r2 = [&](double deg) { return std::pow(cam.Radius(deg * M_PI / 180), 2); };
  EXPECT_NEAR(c.covered_share, (r2(90) - r2(58)) / (r2(122) - r2(58)), 1e-9);
  EXPECT_NEAR(c.elevation_min_deg, 0, 1e-6);
  EXPECT_NEAR(c.elevation_max_deg, 32, 1e-6);
  EXPECT_TRUE(c.Covered(Ray(10, 30)));
  EXPECT_FALSE(c.Covered(Ray(-10, 30)));
  EXPECT_FALSE(c.Covered(Ray(60, 30)));  // above the ring
  int total = 0;
  for (int n : c.counts) total += n;
  EXPECT_EQ(total, 8000);
  // A visibility mask that hides every point of the second view halves the counts.
  const RingCoverage h =
      ComputeCoverage({Eigen::Isometry3d::Identity(), turned}, points,
                      {{}, std::vector<char>(points.size(), 0)}, cal, {8, 16, 5});
  total = 0;
  for (int n : h.counts) total += n;
  EXPECT_EQ(total, 4000);
}

TEST(Coverage, NoPointsNoBand) {
  const RingCoverage c =
      ComputeCoverage({Eigen::Isometry3d::Identity()}, {}, {}, Camera(), {8, 16, 5});
  EXPECT_EQ(c.covered_share, 0);
  EXPECT_TRUE(std::isnan(c.elevation_min_deg));
}

}  // namespace
}  // namespace hm::calibrate
