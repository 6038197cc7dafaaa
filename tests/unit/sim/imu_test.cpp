// The IMU is consistent with the trajectory: strapdown integration of noise-free samples along
// the truth reproduces it; at rest the sensor reads +1 g on z with the configured noise.
#include "sim/imu.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/config.h"
#include "sim/scene.h"
#include "sim/trajectory.h"
#include "stages/common/geometry.h"

namespace hm::sim {
namespace {

class ImuTest : public ::testing::Test {
 protected:
  ImuTest()
      : scene_(BuildScene(DefaultSimOptions().scene)), traj_(PlanPath(scene_, Robot()), Robot()) {
    base_from_imu_ = Eigen::Isometry3d::Identity();
    base_from_imu_.translation() = Eigen::Vector3d(0.04, 0.023, 0.66);  // lever arm on purpose
  }
  static RobotOptions Robot() {
    RobotOptions r = DefaultSimOptions().robot;
    r.speed_m_s = 1.0;
    r.lateral_accel_m_s2 = 0.8;
    return r;
  }
  Eigen::Isometry3d MapFromImu(double t) const { return traj_.MapFromBase(t) * base_from_imu_; }
  Scene scene_;
  Trajectory traj_;
  Eigen::Isometry3d base_from_imu_;
};

TEST_F(ImuTest, IntegratingNoiseFreeSamplesReproducesTheTrajectory) {
  ImuOptions o = DefaultSimOptions().imu;
  o.gyro_noise = o.acc_noise = o.gyro_bias_rw = o.acc_bias_rw = o.gyro_bias0 = o.acc_bias0 = 0;
  const auto f = [&](double t) { return MapFromImu(t); };
  const auto s = SimulateImu(f, 0.0, traj_.duration(), o, 1);
  ASSERT_NEAR(double(s.size()), traj_.duration() * o.rate_hz, 1.0);
  const double dt = 1.0 / o.rate_hz, g = kStandardGravity;
  const size_t k0 = size_t(3.0 * o.rate_hz), k1 = k0 + size_t(12.0 * o.rate_hz);
  ASSERT_LT(k1, s.size());
  Eigen::Matrix3d R = f(s[k0].stamp).linear();
  Eigen::Vector3d p = f(s[k0].stamp).translation();
  Eigen::Vector3d v =
      (f(s[k0].stamp + 1e-3).translation() - f(s[k0].stamp - 1e-3).translation()) / 2e-3;
  double travelled = 0;
  for (size_t k = k0; k < k1; ++k) {
    // Trapezoidal rates, specific force rotated at the interval's midpoint.
    const Eigen::Vector3d w = 0.5 * (s[k].gyro + s[k + 1].gyro);
    const Eigen::Vector3d fs = 0.5 * (s[k].acc + s[k + 1].acc) * g;
    const Eigen::Matrix3d R_mid = R * ExpSO3(0.5 * dt * w);
    const Eigen::Vector3d a = R_mid * fs + Eigen::Vector3d(0, 0, -g);
    p += v * dt + 0.5 * a * dt * dt;
    travelled += (v * dt).norm();
    v += a * dt;
    R = R * ExpSO3(dt * w);
  }
  const Eigen::Isometry3d truth = f(s[k1].stamp);
  ASSERT_GT(travelled, 8.0);  // the window really moves (and turns, in this room)
  EXPECT_LT((p - truth.translation()).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(R.transpose() * truth.linear()).angle() * 180 / M_PI, 0.05);
}

TEST_F(ImuTest, AtRestReadsOneGWithTheConfiguredNoise) {
  ImuOptions o = DefaultSimOptions().imu;  // defaults: noise and biases on
  const auto f = [&](double t) { return MapFromImu(t); };
  const auto s = SimulateImu(f, 0.0, 1.9, o, 5);  // inside the static hold
  Eigen::Vector3d mean_acc = Eigen::Vector3d::Zero(), mean_gyro = Eigen::Vector3d::Zero();
  for (const auto& x : s) mean_acc += x.acc, mean_gyro += x.gyro;
  mean_acc /= double(s.size());
  mean_gyro /= double(s.size());
  // Up to a few σ of initial bias (0.03 m/s² ≈ 0.003 g; 0.002 rad/s) plus averaged noise.
  EXPECT_NEAR(mean_acc.z(), 1.0, 0.015);
  EXPECT_NEAR(mean_acc.head<2>().norm(), 0.0, 0.015);
  EXPECT_LT(mean_gyro.norm(), 0.012);
  double ss = 0;
  for (const auto& x : s) ss += (x.gyro - mean_gyro).squaredNorm();
  const double sigma = std::sqrt(ss / (3.0 * double(s.size() - 1)));
  EXPECT_NEAR(sigma, o.gyro_noise * std::sqrt(o.rate_hz),
              0.1 * o.gyro_noise * std::sqrt(o.rate_hz));
}

}  // namespace
}  // namespace hm::sim
