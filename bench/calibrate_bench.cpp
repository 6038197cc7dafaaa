// calibrate benchmark (run by hand; docs/BENCHMARKS.md "Calibrate"): the stage's algorithms on
// a 2448×2048 ring image bracket and a ≥ 2 M point cloud of a checker-textured box room, with a
// breakdown (fusion, camera edges, LiDAR edges, KDE and solve per bandwidth), and the grid KDE
// against a direct kernel sum on the same data (speed and largest difference).
//
//   build/bench/calibrate_bench [points=2000000] [direct_queries=2000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "formats/yaml_util.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/calibrate/solver.h"
#include "stages/common/camera_model.h"
#include "stages/common/options.h"

namespace {

using hm::calibrate::Frame;
using hm::calibrate::Image8;

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The room: a box around the origin (lidar frame) with a 0.4 m checker on every face.
struct Room {
  Eigen::Vector3d lo{-2.7, -3.3, -1.25}, hi{3.3, 4.7, 1.75};
  bool Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d* p) const {
    double t = INFINITY;
    for (int i = 0; i < 3; ++i) {
      if (d[i] > 1e-12) t = std::min(t, (hi[i] - o[i]) / d[i]);
      if (d[i] < -1e-12) t = std::min(t, (lo[i] - o[i]) / d[i]);
    }
    *p = o + t * d;
    return std::isfinite(t);
  }
  double Albedo(const Eigen::Vector3d& p) const {
    const long k = long(std::floor(p.x() / 0.4)) + long(std::floor(p.y() / 0.4)) +
                   long(std::floor(p.z() / 0.4));
    return (k & 1) ? 0.75 : 0.2;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const size_t n_points = argc > 1 ? std::stoul(argv[1]) : 2000000;
  const int n_direct = argc > 2 ? std::stoi(argv[2]) : 2000;
  const Room room;
  hm::formats::Calibration truth;
  truth.image.rows = 2048;
  truth.image.cols = 2448;
  truth.intrinsics = {1023.5, 1223.5, 1.0005, -0.0004, 0.0006, {-230, 520, 10, 0, 0}};
  const hm::RingCamera cam(truth.intrinsics);
  truth.image.ring_min_px = cam.Radius(58 * M_PI / 180);
  truth.image.ring_max_px = cam.Radius(122 * M_PI / 180);
  truth.camera_from_lidar.linear() = hm::formats::RotationFromRxRyRz(0.003, -0.004, M_PI / 2);
  truth.camera_from_lidar.translation() = Eigen::Vector3d(0.005, 0.01, -0.1);

  // Bracket of three exposures (×¼, ×1, ×4 with clipping), rendered through the truth.
  const Eigen::Isometry3d lidar_from_camera = truth.camera_from_lidar.inverse();
  std::vector<Frame> bracket(3);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 1.5);
  for (auto& b : bracket) {
    b.rows = truth.image.rows, b.cols = truth.image.cols, b.channels = 3;
    b.data.assign(size_t(b.rows) * b.cols * 3, 0);
  }
  for (int u = 0; u < truth.image.rows; ++u) {
    for (int v = 0; v < truth.image.cols; ++v) {
      Eigen::Vector3d ray, p;
      if (!hm::InRing(truth.image, truth.intrinsics, Eigen::Vector2d(u, v)) ||
          !cam.Unproject(Eigen::Vector2d(u, v), &ray)) {
        continue;
      }
      room.Hit(lidar_from_camera.translation(), lidar_from_camera.linear() * ray, &p);
      const double a = room.Albedo(p);
      for (int e = 0; e < 3; ++e) {
        const double val = std::clamp(a * 120 * std::pow(4.0, e - 1) + noise(rng), 0.0, 255.0);
        for (int c = 0; c < 3; ++c)
          bracket[size_t(e)].data[(size_t(u) * truth.image.cols + v) * 3 + c] = uint8_t(val);
      }
    }
  }
  // The stitched cloud: uniform directions over the sphere, intensity from the same checker.
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> intensity;
  std::normal_distribution<double> g(0, 1), rn(0, 0.005);
  for (size_t i = 0; i < n_points; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng)), p;
    room.Hit(Eigen::Vector3d::Zero(), d.normalized(), &p);
    p += rn(rng) * p.normalized();
    xyz.push_back(p.cast<float>());
    intensity.push_back(float(room.Albedo(p) * 200 + noise(rng)));
  }
  std::printf("calibrate_bench: image %dx%d (3 exposures), cloud %zu points\n", truth.image.cols,
              truth.image.rows, xyz.size());

  // The stage's options as configs/defaults.yaml sets them (bandwidths and bound_a are given at
  // 2048 rows, this image's height).
  const auto opt = hm::DefaultOptions<hm::calibrate::CalibrateOptions>("calibrate");
  auto t0 = std::chrono::steady_clock::now();
  const Image8 fused = hm::calibrate::FuseExposures(bracket, opt.fusion);
  std::printf("  fusion (Mertens)            %8.3f s\n", Since(t0));
  t0 = std::chrono::steady_clock::now();
  const Image8 edges =
      hm::calibrate::CameraEdges(fused, truth.image, truth.intrinsics, opt.camera_edges);
  const auto q = hm::calibrate::EdgePixels(edges);
  std::printf("  camera edges (Canny)        %8.3f s  %zu edge pixels\n", Since(t0), q.size());
  t0 = std::chrono::steady_clock::now();
  const auto le = hm::calibrate::ExtractLidarEdges(xyz, intensity, opt.lidar_edges);
  std::printf("  lidar edges (panorama)      %8.3f s  %zu edge points\n", Since(t0),
              le.points.size());

  const hm::calibrate::SolveOptions& so = opt.solve;
  hm::formats::Calibration guess = truth;
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.linear() = hm::formats::RotationFromRxRyRz(0.02, -0.015, 0.025);
  delta.translation() = Eigen::Vector3d(0.03, -0.04, 0.02);
  guess.camera_from_lidar = delta * truth.camera_from_lidar;
  guess.intrinsics.u0 += 4, guess.intrinsics.v0 -= 3;
  guess.intrinsics.c = 1, guess.intrinsics.d = guess.intrinsics.e = 0;
  t0 = std::chrono::steady_clock::now();
  auto qs = hm::calibrate::SubpixelEdges(fused, edges, opt.camera_edges.blur_px);
  hm::calibrate::AddEdgeNormals(fused, opt.camera_edges.blur_px, &qs);
  const auto res = hm::calibrate::Solve(qs, le.points, guess, so);
  const double total_solve = Since(t0);
  for (const auto& r : res.rounds) {
    std::printf(
        "  round h=%4.1f px (0 = point-to-edge refinement): KDE %6.3f s (grid step %g px), "
        "solve %6.3f s, %d iterations, projection error %.3f px\n",
        r.bandwidth_px, r.kde_s, r.grid_step_px, r.solve_s, r.iterations, r.projection_error_px);
  }
  const auto est = hm::calibrate::CanonicalGauge(res.calibration);
  const auto tru = hm::calibrate::CanonicalGauge(truth);
  std::printf(
      "  solve total %.3f s; rotation error %.4f deg, translation error %.4f m, "
      "intrinsics %.3f px\n",
      total_solve,
      Eigen::AngleAxisd(est.camera_from_lidar.linear() * tru.camera_from_lidar.linear().transpose())
              .angle() *
          180 / M_PI,
      (est.camera_from_lidar.translation() - tru.camera_from_lidar.translation()).norm(),
      hm::calibrate::IntrinsicsDifferencePx(tru, est.intrinsics, 4));

  // Grid KDE against the direct kernel sum on the same edge pixels and query points.
  std::uniform_real_distribution<double> U(300, 1748), V(400, 2048);
  std::vector<Eigen::Vector2d> queries(static_cast<size_t>(n_direct));
  for (auto& x : queries) x = Eigen::Vector2d(U(rng), V(rng));
  for (double h : {32.0, 8.0, 2.0}) {
    t0 = std::chrono::steady_clock::now();
    const auto grid = hm::calibrate::BuildKde(edges, h, hm::calibrate::Kernel::kGaussian, 0.25);
    double sink = 0;
    for (const auto& x : queries) sink += hm::calibrate::EvaluateKde(grid, x[0], x[1]);
    const double t_grid = Since(t0);
    t0 = std::chrono::steady_clock::now();
    double worst = 0;
    for (const auto& x : queries) {
      const double d = hm::calibrate::DirectKde(q, x[0], x[1], h, hm::calibrate::Kernel::kGaussian);
      worst = std::max(worst, std::abs(d - hm::calibrate::EvaluateKde(grid, x[0], x[1])));
    }
    const double t_direct = Since(t0);
    std::printf(
        "  KDE h=%4.1f px: grid (build + %d queries) %.4f s, direct sum %.3f s (%.0fx); "
        "largest difference %.2e of the peak %.3e (sum %.3g)\n",
        h, n_direct, t_grid, t_direct, t_direct / t_grid, worst / grid.max_value, grid.max_value,
        sink);
  }
  return 0;
}
