// Shared by tests/unit/common/gicp_test.cpp and bench/gicp_bench.cpp: explicit GICP options
// (the pure core has no defaults of its own), the reference-transform reader for the real
// pair, and a ray-cast LiDAR station scan of a synthetic room with ground truth.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/common/gicp.h"

namespace hm::test {

inline constexpr double kPi = 3.14159265358979323846;

// Every field set, mirroring what configs/defaults.yaml will hold for fine's registration;
// k, ε and the epsilons follow PCL's GICP so that the benchmark compares like with like.
inline GicpOptions GicpTestOptions() {
  GicpOptions o{};
  o.factor = GicpFactor::kGicp;
  o.max_iterations = 64;
  o.max_correspondence_distance_m = 1.0;
  o.num_neighbors = 20;
  o.covariance_epsilon = 1e-3;
  o.rotation_epsilon_rad = 1e-4;
  o.translation_epsilon_m = 1e-4;
  o.damping = 1e-6;
  o.robust_kernel = RobustKernel::kNone;
  o.robust_kernel_width_m = 0.0;
  o.min_inliers = 50;
  o.num_threads = 1;
  return o;
}

// A 4×4 row-major matrix as 16 whitespace-separated numbers (T_target_source.txt).
inline Eigen::Isometry3d ReadMatrix4Text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> M(i / 4, i % 4))) {
      throw std::runtime_error(path + ": expected 16 numbers, read " + std::to_string(i));
    }
  }
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw std::runtime_error(path + ": last row is not 0 0 0 1");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = M;
  return T;
}

// An oriented box: the room (seen from inside) or a solid obstacle.
struct SceneBox {
  Eigen::Isometry3d world_from_box;
  Eigen::Vector3d half_extent_m;
  bool inside;  // true: the ray starts inside and hits the walls from within
};

// A room of 16 × 10 × 4 m with pillars and crates, some of them rotated so that no direction
// of the pose is left to the room's axes alone.
inline std::vector<SceneBox> SyntheticRoom() {
  auto box = [](double x, double y, double z, double yaw_deg, double tilt_deg, Eigen::Vector3d half,
                bool inside) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(x, y, z);
    T.linear() = (Eigen::AngleAxisd(yaw_deg * kPi / 180, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(tilt_deg * kPi / 180, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    return SceneBox{T, half, inside};
  };
  return {box(0, 0, 2, 0, 0, {8, 5, 2}, true),
          box(-4, 2.5, 1, 0, 0, {0.3, 0.3, 1}, false),
          box(3, -2, 0.5, 25, 0, {0.6, 0.4, 0.5}, false),
          box(5, 3, 0.75, -40, 0, {1.0, 0.5, 0.75}, false),
          box(0.5, 3.5, 0.4, 10, 15, {0.8, 0.6, 0.4}, false),
          box(-5, -3, 1.5, 60, 0, {0.25, 1.2, 1.5}, false)};
}

// Distance along unit ray (o, d) to `b`'s surface, +inf on a miss (slab method in box frame).
inline double RayBox(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Isometry3d box_from_world = b.world_from_box.inverse();
  const Eigen::Vector3d ob = box_from_world * o;
  const Eigen::Vector3d db = box_from_world.linear() * d;
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(db[a]) < 1e-12) {
      if (std::abs(ob[a]) > b.half_extent_m[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (-b.half_extent_m[a] - ob[a]) / db[a];
    double t1 = (b.half_extent_m[a] - ob[a]) / db[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far) return std::numeric_limits<double>::infinity();
  const double t = b.inside ? t_far : t_near;
  return t > 0.0 ? t : std::numeric_limits<double>::infinity();
}

// A stationary 360° scan (elevation −60°…+85°, like the gimbal sweep) from `world_from_lidar`,
// points in the lidar frame with Gaussian range noise `range_sigma_m` [m].
inline std::vector<Eigen::Vector3d> SimulateStationScan(const std::vector<SceneBox>& scene,
                                                        const Eigen::Isometry3d& world_from_lidar,
                                                        int num_rays, double range_sigma_m,
                                                        unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, range_sigma_m);
  const double z_lo = std::sin(-60.0 * kPi / 180), z_hi = std::sin(85.0 * kPi / 180);
  const Eigen::Vector3d origin = world_from_lidar.translation();
  const Eigen::Isometry3d lidar_from_world = world_from_lidar.inverse();
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(num_rays));
  for (int i = 0; i < num_rays; ++i) {
    // Uniform directions on the band of the sphere (uniform in z and azimuth).
    const double z = z_lo + (z_hi - z_lo) * uni(rng);
    const double phi = 2.0 * kPi * uni(rng);
    const double rxy = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d d_lidar(rxy * std::cos(phi), rxy * std::sin(phi), z);
    const Eigen::Vector3d d = world_from_lidar.linear() * d_lidar;
    double range = std::numeric_limits<double>::infinity();
    for (const SceneBox& b : scene) range = std::min(range, RayBox(b, origin, d));
    if (!std::isfinite(range) || range > 40.0) continue;
    points.push_back(lidar_from_world * (origin + (range + noise(rng)) * d));
  }
  return points;
}

// A pose from a position [m] and yaw, pitch, roll [deg] (R = Rz·Ry·Rx, FRAMES.md).
inline Eigen::Isometry3d PoseYpr(double x, double y, double z, double yaw_deg, double pitch_deg,
                                 double roll_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = (Eigen::AngleAxisd(yaw_deg * kPi / 180, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * kPi / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * kPi / 180, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

}  // namespace hm::test
