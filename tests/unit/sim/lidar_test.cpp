// Physics of the Mid-360 model: points on the mesh within the noise model, range-noise
// statistics, coverage growth, reflectivity (retro-reflectors, NIR vs visible), dropouts and
// motion distortion.
#include "sim/lidar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/config.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "sim/trajectory.h"
#include "stages/common/geometry.h"

namespace hm::sim {
namespace {

Eigen::Isometry3d At(double x, double y, double z, double yaw_deg = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Heading rate of the base at t [rad/s] (central difference over 0.1 s).
double LogRate(const Trajectory& traj, double t) {
  const Eigen::Matrix3d a = traj.BuildingFromBase(t - 0.05).linear();
  const Eigen::Matrix3d b = traj.BuildingFromBase(t + 0.05).linear();
  return Eigen::AngleAxisd(a.transpose() * b).angle() / 0.1;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[size_t(q * (v.size() - 1))];
}

class LidarTest : public ::testing::Test {
 protected:
  LidarTest() : scene_(BuildScene(DefaultSimOptions().scene)), caster_(scene_) {}
  std::vector<LidarPoint> Static(const LidarOptions& o, const Eigen::Isometry3d& pose, long long n,
                                 uint64_t seed = 3) {
    return SimulateLidar(
        scene_, caster_, o, [&](double) { return pose; }, 0, n, 0.0, seed);
  }
  Scene scene_;
  RayCaster caster_;
};

TEST_F(LidarTest, PointsLieOnTheMeshWithinTheNoiseModel) {
  LidarOptions o = DefaultSimOptions().lidar;
  o.mixed_prob = 0;  // mixed returns lie between surfaces by design; tested below
  const auto pose = At(3.0, 2.0, 0.7, 20);
  const auto pts = Static(o, pose, 100000);
  ASSERT_GT(pts.size(), 90000u);  // a closed room returns nearly every pulse
  const double sa = o.angle_sigma_deg * M_PI / 180;
  int outside = 0;
  std::vector<double> normalized;
  for (const auto& p : pts) {
    const double r = p.xyz.norm();
    // Range noise along the beam plus the lateral offset of a beam that left in another
    // direction (2-D Gaussian of σ_a per axis: |δ| < 4.5 σ_a with probability 1 − 4e-5).
    const double bound = 4.5 * RangeSigma(o, r) + 4.5 * r * sa;
    const double d = caster_.Distance(pose * p.xyz);
    if (d > bound) ++outside;
    normalized.push_back(d / RangeSigma(o, r));
  }
  EXPECT_LT(outside, int(0.001 * pts.size())) << "points off the mesh beyond the noise model";
  // And not trivially: the noise is really there (median distance ≈ 0.67 σ·cos i, > 0.1 σ).
  EXPECT_GT(Quantile(normalized, 0.5), 0.1);
}

TEST_F(LidarTest, RangeNoiseMatchesTheConfiguredSigma) {
  LidarOptions o = DefaultSimOptions().lidar;
  o.angle_sigma_deg = 0;
  o.mixed_prob = 0;
  const auto pts = Static(o, At(1.5, 1.5, 1.0, 0), 200000);
  // Normalised residuals overall, and raw residuals per range band against the model.
  std::vector<double> z;
  double near_ss = 0, near_model = 0, far_ss = 0, far_model = 0;
  int near_n = 0, far_n = 0;
  for (const auto& p : pts) {
    const double res = p.xyz.norm() - p.true_range;
    z.push_back(res / RangeSigma(o, p.true_range));
    if (p.true_range < 2.5) {
      near_ss += res * res, near_model += std::pow(RangeSigma(o, p.true_range), 2), ++near_n;
    } else if (p.true_range > 5.0) {
      far_ss += res * res, far_model += std::pow(RangeSigma(o, p.true_range), 2), ++far_n;
    }
  }
  const double mean = std::accumulate(z.begin(), z.end(), 0.0) / z.size();
  double var = 0;
  for (double v : z) var += (v - mean) * (v - mean);
  var /= z.size() - 1;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(var), 1.0, 0.01);
  ASSERT_GT(near_n, 5000);
  ASSERT_GT(far_n, 5000);
  EXPECT_NEAR(std::sqrt(near_ss / near_model), 1.0, 0.03);
  EXPECT_NEAR(std::sqrt(far_ss / far_model), 1.0, 0.03);
  // The far band is noisier in metres, as the model says (σ grows with range).
  EXPECT_GT(far_ss / far_n, 1.2 * near_ss / near_n);
}

TEST(LidarPattern, CoverageGrowsWithIntegrationTimeAsDocumented) {
  LidarOptions o = DefaultSimOptions().lidar;
  // sim/README.md's table (0.5° cells): 0.1 s ≈ 0.19 (a 32-line LiDAR: 32/118 ≈ 0.27),
  // 1 s ≈ 0.81, 2 s ≈ 0.99.
  const double c01 = PatternCoverage(o, 0.1, 0.5), c02 = PatternCoverage(o, 0.2, 0.5);
  const double c05 = PatternCoverage(o, 0.5, 0.5), c1 = PatternCoverage(o, 1.0, 0.5);
  const double c2 = PatternCoverage(o, 2.0, 0.5);
  EXPECT_GT(c01, 0.15);
  EXPECT_LT(c01, 0.30);
  // Non-repetitive: the second 0.1 s adds nearly as much as the first did.
  EXPECT_GT(c02, 1.7 * c01);
  EXPECT_LT(c02, c05);
  EXPECT_LT(c05, c1);
  EXPECT_GT(c1, 0.75);
  EXPECT_GT(c2, 0.97);
  // Every direction stays inside the FoV.
  for (long long k = 0; k < 50000; k += 7) {
    const double el = std::asin(PatternDirection(o, k).z()) * 180 / M_PI;
    ASSERT_GE(el, o.fov_min_deg - 1e-9);
    ASSERT_LE(el, o.fov_max_deg + 1e-9);
  }
}

TEST_F(LidarTest, RetroReflectorsAbove150AndDiffuseAtMost150) {
  LidarOptions o = DefaultSimOptions().lidar;
  // Facing the sticker on the column's −x face from 1.2 m.
  const Room& r = scene_.rooms[0];
  const auto pose = At(0.5 * (r.x0 + r.x1) - 1.4, 0.5 * (r.y0 + r.y1), 1.3, 0);
  const auto pts = Static(o, pose, 400000);
  const int retro = scene_.MaterialIndex("retro_sticker");
  const int fabric = scene_.MaterialIndex("black_fabric"), poster = scene_.MaterialIndex("poster");
  int n_retro = 0;
  for (const auto& p : pts) {
    const int m = scene_.face_material[p.face];
    if (m == retro) {
      ++n_retro;
      EXPECT_GT(p.intensity, 150.0);
    } else {
      EXPECT_LE(p.intensity, 150.0);
    }
  }
  // From the room's other half, where the sofa and both posters are in view: reflectivity
  // recovered as intensity / (150 cos i) where the beam meets the surface squarely enough.
  const auto pose_b = At(r.x1 - 2.5, r.y0 + 1.5, 0.9, 90);
  std::vector<double> fabric_rho, poster_rho;
  for (const auto& p : Static(o, pose_b, 400000)) {
    const int m = scene_.face_material[p.face];
    if (m != fabric && m != poster) continue;
    const Eigen::Vector3d d = pose_b.linear() * p.xyz.normalized();
    const double cos_i = std::abs(scene_.FaceNormal(p.face).dot(d));
    if (cos_i < 0.5) continue;
    (m == fabric ? fabric_rho : poster_rho).push_back(p.intensity / (150.0 * cos_i));
  }
  ASSERT_GT(fabric_rho.size(), 100u);
  ASSERT_GT(poster_rho.size(), 100u);
  // Black fabric: darkest in the visible, brighter than the poster at 905 nm (the failure case
  // of mutual-information calibration), each at its configured reflectivity.
  EXPECT_LT(scene_.materials[fabric].albedo.mean(), 0.1);
  EXPECT_GT(scene_.materials[poster].albedo.mean(), 0.5);
  EXPECT_NEAR(Quantile(fabric_rho, 0.5), scene_.materials[fabric].nir, 0.05);
  EXPECT_NEAR(Quantile(poster_rho, 0.5), scene_.materials[poster].nir, 0.05);
  EXPECT_GT(Quantile(fabric_rho, 0.5), Quantile(poster_rho, 0.5) + 0.15);
}

TEST_F(LidarTest, GlossyPanelDropsReturnsAtItsRate) {
  LidarOptions o = DefaultSimOptions().lidar;
  o.angle_sigma_deg = 0;
  o.mixed_prob = 0;
  const Room& r = scene_.rooms[0];
  const auto pose = At(r.x1 - 2.0, 0.5 * (r.y0 + r.y1), 1.6, 0);
  const long long n = 400000;
  const auto pts = Static(o, pose, n);
  const int glossy = scene_.MaterialIndex("glossy_panel");
  long long returned = 0, geometric = 0;
  for (const auto& p : pts) returned += scene_.face_material[p.face] == glossy;
  for (long long k = 0; k < n; ++k) {
    Hit h;
    if (caster_.Cast(pose.translation(), pose.linear() * PatternDirection(o, k), &h) &&
        scene_.face_material[h.face] == glossy) {
      ++geometric;
    }
  }
  ASSERT_GT(geometric, 2000);
  const double kept = double(returned) / double(geometric);
  EXPECT_NEAR(kept, 1.0 - scene_.materials[glossy].dropout, 0.05);
}

TEST_F(LidarTest, MixedReturnsOnlyAtDepthEdges) {
  LidarOptions o = DefaultSimOptions().lidar;
  o.angle_sigma_deg = 0;
  const auto pts = Static(o, At(3.0, 2.0, 0.7, 0), 200000);
  std::vector<double> mixed_d, clean_d;  // |range error| in units of the noise σ
  for (const auto& p : pts) {
    (p.mixed ? mixed_d : clean_d)
        .push_back(std::abs(p.xyz.norm() - p.true_range) / RangeSigma(o, p.true_range));
  }
  EXPECT_GT(mixed_d.size(), 50u);                // the room has depth edges (column, furniture)
  EXPECT_LT(mixed_d.size(), 0.05 * pts.size());  // and they are rare
  // Mixed ranges float between the two surfaces: far beyond the noise of a clean return
  // (whose median |error| is 0.67 σ).
  EXPECT_NEAR(Quantile(clean_d, 0.5), 0.674, 0.03);
  EXPECT_GT(Quantile(mixed_d, 0.5), 3.0);
}

TEST_F(LidarTest, MotionDistortionFollowsTheTrueTrajectory) {
  RobotOptions ro = DefaultSimOptions().robot;
  ro.speed_m_s = 1.0;
  ro.lateral_accel_m_s2 = 1.0;
  const Trajectory traj(PlanPath(scene_, ro), ro);
  LidarOptions o = DefaultSimOptions().lidar;
  o.mixed_prob = 0;
  Eigen::Isometry3d base_from_lidar = At(0, 0, 0.7);
  auto pose = [&](double t) { return traj.BuildingFromBase(t) * base_from_lidar; };
  // A frame in a turn (the distortion is largest when rotating).
  double t_turn = 0, best = 0;
  for (double t = 3; t < traj.duration() - 3; t += 0.05) {
    const double w = LogRate(traj, t);
    if (w > best) best = w, t_turn = t;
  }
  ASSERT_GT(best, 0.3) << "no turn found";
  const long long k0 = (long long)std::llround(t_turn * o.points_per_s);
  const auto pts = SimulateLidar(scene_, caster_, o, pose, k0, k0 + 20000, 0.0, 11);
  const Eigen::Isometry3d at_stamp = pose(double(k0) / o.points_per_s);
  std::vector<double> per_point, frame_pose;
  for (const auto& p : pts) {
    per_point.push_back(caster_.Distance(pose(p.t) * p.xyz));
    frame_pose.push_back(caster_.Distance(at_stamp * p.xyz));
  }
  // With the per-point poses the frame is consistent; ignoring the motion it is not.
  EXPECT_LT(Quantile(per_point, 0.95), 0.05);
  EXPECT_GT(Quantile(frame_pose, 0.95), 2.0 * Quantile(per_point, 0.95));
}

}  // namespace
}  // namespace hm::sim

namespace hm::sim {
namespace {

// The configured gimbal states (configs/simulate.yaml) cover 360° × 300° with the Mid-360's
// FoV: every direction above −60° elevation in the base frame falls in some state's FoV.
TEST(Gimbal, DefaultStatesCover360By300) {
  const SimOptions o = PresetOptions("tiny", 1);
  ASSERT_EQ(o.station.pitch_deg.size(), o.station.yaw_deg.size());
  int missed = 0, total = 0;
  for (int i = 0; i < 360; i += 2) {
    for (double el = -60; el <= 90; el += 2) {
      const double a = i * M_PI / 180, e = el * M_PI / 180;
      const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      bool seen = false;
      for (size_t k = 0; k < o.station.pitch_deg.size() && !seen; ++k) {
        const Eigen::Isometry3d base_from_lidar =
            BaseFromLidar(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(),
                          Eigen::Isometry3d::Identity(), o.station.pitch_deg[k] * M_PI / 180,
                          o.station.yaw_deg[k] * M_PI / 180);
        const Eigen::Vector3d dl = base_from_lidar.linear().transpose() * d;
        const double el_l = std::asin(std::clamp(dl.z(), -1.0, 1.0)) * 180 / M_PI;
        seen = el_l >= o.lidar.fov_min_deg && el_l <= o.lidar.fov_max_deg;
      }
      missed += !seen;
      ++total;
    }
  }
  EXPECT_EQ(missed, 0) << "of " << total << " directions";
}

}  // namespace
}  // namespace hm::sim
