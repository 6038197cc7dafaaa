#include "tests/unit/calibrate/synthetic.h"

#include <cmath>
#include <random>

#include "formats/yaml_util.h"
#include "stages/common/camera_model.h"

namespace hm::calibrate::test {

Synthetic MakeSynthetic(int rows, unsigned seed, double noise_m) {
  Synthetic s;
  const double k = rows / 2048.0;
  auto& c = s.truth;
  c.image.rows = rows;
  c.image.cols = int(std::lround(rows * 1.1953));
  c.intrinsics.u0 = 0.5 * (rows - 1) + 1.3;
  c.intrinsics.v0 = 0.5 * (c.image.cols - 1) - 2.1;
  c.intrinsics.c = 1.001;
  c.intrinsics.d = -0.0008;
  c.intrinsics.e = 0.0012;
  c.intrinsics.a = {-230 * k, 520 * k, 10 * k};
  const RingCamera cam0(c.intrinsics);
  c.image.ring_min_px = cam0.Radius(58 * M_PI / 180);
  c.image.ring_max_px = cam0.Radius(122 * M_PI / 180);
  c.camera_from_lidar.linear() = formats::RotationFromRxRyRz(0.004, -0.006, M_PI / 2 + 0.01);
  c.camera_from_lidar.translation() = Eigen::Vector3d(0.01, -0.02, -0.1);

  // Segments on the walls of a 6 × 8 × 3 m room (lidar at (2.5, 3.5, 1.2) from a corner).
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, noise_m);
  const Eigen::Vector3d lo(-2.5, -3.5, -1.2), hi(3.5, 4.5, 1.8);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segs;
  for (int i = 0; i < 160; ++i) {
    const int wall = i % 4;
    const bool vertical = (i / 4) % 2 == 0;
    auto on_wall = [&](double a, double z) {
      switch (wall) {
        case 0:
          return Eigen::Vector3d(lo.x() + a * (hi.x() - lo.x()), lo.y(), z);
        case 1:
          return Eigen::Vector3d(lo.x() + a * (hi.x() - lo.x()), hi.y(), z);
        case 2:
          return Eigen::Vector3d(lo.x(), lo.y() + a * (hi.y() - lo.y()), z);
        default:
          return Eigen::Vector3d(hi.x(), lo.y() + a * (hi.y() - lo.y()), z);
      }
    };
    const double a = U(rng), z = lo.z() + U(rng) * (hi.z() - lo.z());
    const double len = 0.3 + 0.7 * U(rng);
    if (vertical) {
      segs.push_back({on_wall(a, z), on_wall(a, std::min(hi.z(), z + len))});
    } else {
      const double span = wall < 2 ? hi.x() - lo.x() : hi.y() - lo.y();
      segs.push_back({on_wall(a, z), on_wall(std::min(1.0, a + len / span), z)});
    }
  }
  s.segments = segs;
  s.camera_edges = RenderView(s, Eigen::Isometry3d::Identity());
  for (const auto& [a, b] : segs) {
    const double len = (b - a).norm();
    for (double t = 0; t <= len; t += 0.02) {
      s.points.push_back(a + (b - a) * (t / len) + Eigen::Vector3d(N(rng), N(rng), N(rng)));
    }
  }
  return s;
}

Image8 RenderView(const Synthetic& s, const Eigen::Isometry3d& lidar_from_ref) {
  const formats::Calibration& c = s.truth;
  Image8 img;
  img.rows = c.image.rows;
  img.cols = c.image.cols;
  img.data.assign(size_t(c.image.rows) * c.image.cols, 0);
  const RingCamera cam(c.intrinsics);
  const Eigen::Isometry3d camera_from_ref = c.camera_from_lidar * lidar_from_ref;
  for (const auto& [a, b] : s.segments) {
    const double len = (b - a).norm();
    for (double t = 0; t <= len; t += 0.001) {
      const Eigen::Vector3d p = a + (b - a) * (t / len);
      Eigen::Vector2d uv;
      if (!cam.Project(camera_from_ref * p, &uv) || !InRing(c.image, c.intrinsics, uv)) continue;
      const int u = int(std::lround(uv[0])), v = int(std::lround(uv[1]));
      img.data[size_t(u) * c.image.cols + v] = 255;
    }
  }
  return img;
}

}  // namespace hm::calibrate::test
