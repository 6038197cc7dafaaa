#include "sim/imu.h"

#include <cmath>
#include <random>

#include "stages/common/geometry.h"

namespace hm::sim {

void ImuKinematics(const std::function<Eigen::Isometry3d(double)>& map_from_imu, double t,
                   Eigen::Vector3d* gyro, Eigen::Vector3d* specific_force) {
  // h = 1 ms: truncation error O(h²) stays far below the sensor noise while rounding of
  // positions (|p| < 100 m) contributes < 1e-8 m/s².
  const double h = 1e-3;
  const Eigen::Isometry3d a = map_from_imu(t - h), b = map_from_imu(t), c = map_from_imu(t + h);
  *gyro = LogSO3(a.linear().transpose() * c.linear()) / (2 * h);  // body rate, IMU frame
  const Eigen::Vector3d acc = (c.translation() - 2 * b.translation() + a.translation()) / (h * h);
  const Eigen::Vector3d g(0, 0, -kStandardGravity);
  *specific_force = b.linear().transpose() * (acc - g);
}

std::vector<formats::ImuSample> SimulateImu(
    const std::function<Eigen::Isometry3d(double)>& map_from_imu, double t0, double t1,
    const ImuOptions& o, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  auto vec = [&] { return Eigen::Vector3d(n(rng), n(rng), n(rng)); };
  const double dt = 1.0 / o.rate_hz;
  Eigen::Vector3d bg = o.gyro_bias0 * vec(), ba = o.acc_bias0 * vec();
  std::vector<formats::ImuSample> out;
  const long long count = (long long)std::floor((t1 - t0) * o.rate_hz);
  out.reserve(size_t(count));
  for (long long k = 0; k < count; ++k) {
    formats::ImuSample s;
    s.stamp = t0 + double(k) * dt;
    Eigen::Vector3d w, f;
    ImuKinematics(map_from_imu, s.stamp, &w, &f);
    // Discrete white noise: σ_d = density · √rate; bias random walk: σ = density · √dt.
    s.gyro = w + bg + o.gyro_noise * std::sqrt(o.rate_hz) * vec();
    s.acc = (f + ba + o.acc_noise * std::sqrt(o.rate_hz) * vec()) / kStandardGravity;
    bg += o.gyro_bias_rw * std::sqrt(dt) * vec();
    ba += o.acc_bias_rw * std::sqrt(dt) * vec();
    out.push_back(s);
  }
  return out;
}

}  // namespace hm::sim
