// LiDAR edges on a synthetic cloud: a sphere of returns with a reflectivity step; a nearer
// occluder must not blend into the pixels behind it (depth-consistency test).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stages/calibrate/core.h"

namespace hm::calibrate {
namespace {

LidarEdgeOptions Opts() {
  LidarEdgeOptions o;
  o.rows = 180;
  o.cols = 360;
  o.depth_tolerance = 0.03;
  o.min_range_m = 0.3;
  o.smooth_px = 1.0;
  o.canny_low = 20;
  o.canny_high = 60;
  o.voxel_m = 0.02;
  o.max_points = 100000;
  return o;
}

TEST(LidarEdges, ReflectivityStepGivesEdgePointsOnIt) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> az(-M_PI, M_PI), el(-0.5, 0.5);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> in;
  for (int i = 0; i < 400000; ++i) {
    const double a = az(rng), e = el(rng);
    xyz.emplace_back(Eigen::Vector3d(4 * std::cos(e) * std::cos(a), 4 * std::cos(e) * std::sin(a),
                                     4 * std::sin(e))
                         .cast<float>());
    in.push_back(a > 0.5 ? 200.f : 40.f);  // step at azimuth 0.5 rad (and at ±π)
  }
  const LidarEdges le = ExtractLidarEdges(xyz, in, Opts());
  ASSERT_GT(le.points.size(), 50u);
  for (const auto& p : le.points) {
    const double a = std::atan2(p.y(), p.x());
    const double d = std::min(std::abs(a - 0.5), M_PI - std::abs(a));
    EXPECT_LT(d, 3 * M_PI / 180) << p.transpose();
    EXPECT_NEAR(p.norm(), 4.0, 0.05);
  }
}

TEST(LidarEdges, HiddenPointsDoNotBlendIn) {
  // A uniform wall at 4 m and, in front of part of it, a uniform panel at 2 m of the same
  // reflectivity: no reflectivity edge at all if the hidden wall returns are kept out.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> az(-1.0, 1.0), el(-0.4, 0.4);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> in;
  for (int i = 0; i < 200000; ++i) {
    const double a = az(rng), e = el(rng);
    const Eigen::Vector3d dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    xyz.push_back((4.0 * dir).cast<float>());
    in.push_back(a < 0 ? 30.f : 120.f);  // the wall has a step, hidden behind the panel
    if (a < 0.3) {
      xyz.push_back((2.0 * dir).cast<float>());
      in.push_back(120.f);
    }
  }
  const LidarEdges le = ExtractLidarEdges(xyz, in, Opts());
  for (const auto& p : le.points) {
    const double a = std::atan2(p.y(), p.x());
    EXPECT_GT(std::abs(a), 0.1) << "edge of the hidden step leaked through at " << p.transpose();
  }
}

TEST(LidarEdges, FarSideOfADepthStepIsDroppedOnRequest) {
  // A panel at 2 m (azimuth < 0) in front of a wall at 4 m. The wall has two reflectivity
  // steps: one a pixel beyond the panel's silhouette (where, seen from another viewpoint, the
  // panel's edge would cover or reveal it) and one far from it. With occlusion_window_px the
  // first goes, the second stays.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> az(-1.0, 1.0), el(-0.4, 0.4);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> in;
  const double deg = M_PI / 180;
  for (int i = 0; i < 300000; ++i) {
    const double a = az(rng), e = el(rng);
    const Eigen::Vector3d dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    xyz.push_back(((a < 0 ? 2.0 : 4.0) * dir).cast<float>());
    in.push_back(a < 0 ? 60.f : (a < 1.5 * deg || a > 0.5 ? 30.f : 120.f));
  }
  auto count = [&](const LidarEdges& le, double lo, double hi) {
    int n = 0;
    for (const auto& p : le.points) {
      const double a = std::atan2(p.y(), p.x());
      n += p.norm() > 3 && a > lo && a < hi;
    }
    return n;
  };
  LidarEdgeOptions o = Opts();  // 1 deg per pixel
  const LidarEdges all = ExtractLidarEdges(xyz, in, o);
  o.occlusion_window_px = 3;
  o.occlusion_tolerance = 0.05;
  const LidarEdges kept = ExtractLidarEdges(xyz, in, o);
  EXPECT_GT(count(all, 0.5 * deg, 3 * deg), 10);  // the step beside the silhouette
  EXPECT_EQ(count(kept, -1, 3 * deg), 0);
  EXPECT_GT(count(kept, 0.5 - 3 * deg, 0.5 + 3 * deg), 10);  // the step away from it stays
}

}  // namespace
}  // namespace hm::calibrate
