#include "tests/unit/coarse/synthetic.h"

#include <cmath>
#include <limits>
#include <random>

#include "stages/common/geometry.h"

namespace hm::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab intersection; returns entry distance (> 0) or inf.
double EnterBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = -kInf, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return kInf;
      continue;
    }
    double s0 = (b.lo[a] - o[a]) / d[a], s1 = (b.hi[a] - o[a]) / d[a];
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0);
    t1 = std::min(t1, s1);
  }
  return (t0 <= t1 && t0 > 0) ? t0 : kInf;
}

// Time warp: 0 during the hold, then a smooth (C²) ramp to unit rate over 1 s.
double Warp(double t, double hold) {
  const double x = t - hold;
  if (x <= 0) return 0;
  if (x < 1) return x * x * x - 0.5 * x * x * x * x;
  return 0.5 + (x - 1);
}

}  // namespace

double SyntheticScene::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  double best = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) continue;
    const double s = ((d[a] > 0 ? room.hi[a] : room.lo[a]) - o[a]) / d[a];
    if (s > 0) best = std::min(best, s);
  }
  for (const Box& b : solids) best = std::min(best, EnterBox(b, o, d));
  return best;
}

double SyntheticScene::SurfaceDistance(const Eigen::Vector3d& p) const {
  double best = kInf;
  for (int a = 0; a < 3; ++a) {
    best = std::min({best, std::abs(p[a] - room.lo[a]), std::abs(p[a] - room.hi[a])});
  }
  for (const Box& b : solids) {
    const Eigen::Vector3d q = p.cwiseMax(b.lo).cwiseMin(b.hi);
    double d = (p - q).norm();
    if (d == 0) {  // inside: distance to the nearest face
      d = kInf;
      for (int a = 0; a < 3; ++a) d = std::min({d, p[a] - b.lo[a], b.hi[a] - p[a]});
    }
    best = std::min(best, d);
  }
  return best;
}

Eigen::Isometry3d SyntheticMapFromBase(const SyntheticRunOptions& o, double t) {
  if (o.corridor) {
    // Speed 1 ± 0.4 m/s after the ramp, a gentle sway across the corridor.
    const double w = Warp(t, o.hold_s);
    const double x = o.speed_scale * (w + 0.4 * w * std::sin(0.5 * w) / (1 + 0.5 * w));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::AngleAxisd(0.05 * std::sin(0.4 * x), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, 0.2 * std::sin(0.3 * x), 0.3);
    return T;
  }
  const double u = o.speed_scale * Warp(t, o.hold_s);
  const Eigen::Vector3d p(10 + 6 * std::sin(0.3 * u), 3 * std::sin(0.6 * u),
                          0.3 + 0.05 * std::sin(u));
  const double yaw = std::atan2(1.8 * std::cos(0.6 * u), 1.8 * std::cos(0.3 * u));
  const double roll = 0.02 * std::sin(1.3 * u), pitch = 0.03 * std::sin(0.9 * u + 0.5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

SyntheticRun MakeSyntheticRun(const SyntheticRunOptions& o) {
  SyntheticRun run;
  run.scene.room = {Eigen::Vector3d(-2, -6, 0), Eigen::Vector3d(22, 6, 3.5)};
  if (o.corridor) {
    run.scene.room = {Eigen::Vector3d(-22, -1, 0), Eigen::Vector3d(62, 1, 3)};
  } else {
    run.scene.solids = {{Eigen::Vector3d(1, 4, 0), Eigen::Vector3d(1.6, 4.6, 3.5)},
                        {Eigen::Vector3d(19, -4.8, 0), Eigen::Vector3d(19.6, -4.2, 3.5)},
                        {Eigen::Vector3d(9, 4.5, 0), Eigen::Vector3d(11, 5.2, 1.0)},
                        {Eigen::Vector3d(6, -5.5, 0), Eigen::Vector3d(7.5, -4.5, 1.5)},
                        {Eigen::Vector3d(14, 4.2, 0), Eigen::Vector3d(14.5, 4.7, 2.2)},
                        {Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(0, -1, 0.8)}};
  }
  run.base_from_lidar = MakeIsometry(Eigen::Vector3d(0, 0.02, 0), Eigen::Vector3d(0.1, 0, 0.5));
  run.lidar_from_imu =
      MakeIsometry(Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0.011, 0.02329, -0.04412));
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto map_from_lidar = [&](double t) { return SyntheticMapFromBase(o, t) * run.base_from_lidar; };
  auto map_from_imu = [&](double t) { return map_from_lidar(t) * run.lidar_from_imu; };
  const double frame_s = 0.1;
  const double golden = 0.6180339887498949, plastic = 0.7548776662466927;
  long long k_total = 0;
  for (double stamp = 0; stamp + frame_s <= o.duration_s + 1e-9; stamp += frame_s) {
    coarse::LidarFrame f;
    f.stamp = stamp;
    for (int k = 0; k < o.points_per_frame; ++k, ++k_total) {
      const float t = static_cast<float>(frame_s * (k + 1) / o.points_per_frame);
      const double az = 2 * M_PI * std::fmod(k_total * golden, 1.0);
      const double el = (-7 + 59 * std::fmod(k_total * plastic, 1.0)) * M_PI / 180;
      const Eigen::Vector3d dl(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                               std::sin(el));
      const Eigen::Isometry3d T = map_from_lidar(o.distort ? stamp + t : stamp + frame_s);
      const double r = run.scene.Cast(T.translation(), T.linear() * dl);
      if (!std::isfinite(r) || r > 40) continue;
      f.xyz.push_back(dl * (r + o.range_sigma_m * unit(rng)));
      f.t.push_back(o.distort ? t : static_cast<float>(frame_s));
      f.intensity.push_back(static_cast<float>(50 + 10 * std::floor(r)));
    }
    run.frames.push_back(std::move(f));
  }
  const double h = 1e-3, g = 9.80665;
  for (double t = 0; t <= o.duration_s + 0.05; t += 0.005) {
    const Eigen::Isometry3d Tm = map_from_imu(t - h), T0 = map_from_imu(t),
                            Tp = map_from_imu(t + h);
    formats::ImuSample s;
    s.stamp = t;
    s.gyro = LogSO3(Tm.linear().transpose() * Tp.linear()) / (2 * h) + o.gyro_bias;
    const Eigen::Vector3d acc_map =
        (Tp.translation() - 2 * T0.translation() + Tm.translation()) / (h * h);
    s.acc = T0.linear().transpose() * (acc_map + Eigen::Vector3d(0, 0, g)) + o.acc_bias;
    for (int a = 0; a < 3; ++a) {
      s.gyro[a] += o.gyro_sigma * unit(rng);
      s.acc[a] += o.acc_sigma * unit(rng);
    }
    run.imu.push_back(s);
    run.truth.push_back({t, SyntheticMapFromBase(o, t)});
  }
  return run;
}

}  // namespace hm::test
