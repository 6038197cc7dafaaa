// The Mid-360's built-in IMU: angular rate and specific force of the IMU frame along the true
// trajectory (central differences of map_from_imu, so lever-arm and centripetal terms come
// for free), white noise, bias random walk, output in g as the sensor reports it.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "formats/session.h"
#include "stages/common/geometry.h"  // kStandardGravity: the sensor reports acc in g

namespace hm::sim {

struct ImuOptions {
  double rate_hz;                          // sample rate [Hz]
  double gyro_noise;                       // gyro white-noise density [rad/s/√Hz]
  double acc_noise;                        // accelerometer white-noise density [m/s²/√Hz]
  double gyro_bias_rw;                     // gyro bias random walk [rad/s²/√Hz]
  double acc_bias_rw;                      // accelerometer bias random walk [m/s³/√Hz]
  double gyro_bias0;                       // initial gyro bias 1σ per axis [rad/s]
  double acc_bias0;                        // initial accelerometer bias 1σ per axis [m/s²]
  std::vector<double> lidar_from_imu_t_m;  // IMU origin in the
                                           // lidar frame [m]
};

// True angular rate [rad/s] and specific force [m/s²] of the IMU frame at time t.
void ImuKinematics(const std::function<Eigen::Isometry3d(double)>& map_from_imu, double t,
                   Eigen::Vector3d* gyro, Eigen::Vector3d* specific_force);

// Samples at t0, t0 + 1/rate, … < t1 (session clock); acc in g.
std::vector<formats::ImuSample> SimulateImu(
    const std::function<Eigen::Isometry3d(double)>& map_from_imu, double t0, double t1,
    const ImuOptions& o, uint64_t seed);

}  // namespace hm::sim
