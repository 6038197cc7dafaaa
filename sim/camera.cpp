#include "sim/camera.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <stdexcept>

#include "formats/atomic_file.h"
#include "formats/yaml_util.h"
#include "sim/rng.h"
#include "stages/common/camera_model.h"

namespace hm::sim {

formats::Calibration NominalCalibration(const CameraOptions& o) {
  if (o.from_lidar_rxyz_deg.size() != 3 || o.from_lidar_t_m.size() != 3 || o.a_px.size() < 2) {
    throw std::invalid_argument(
        "camera: from_lidar_rxyz_deg/from_lidar_t_m need 3 values, a_px ≥ 2");
  }
  formats::Calibration c;
  const double k = o.rows / 2048.0;
  c.intrinsics.u0 = 0.5 * (o.rows - 1);
  c.intrinsics.v0 = 0.5 * (o.cols - 1);
  c.intrinsics.c = 1.0;
  c.intrinsics.d = 0.0;
  c.intrinsics.e = 0.0;
  for (double a : o.a_px) c.intrinsics.a.push_back(a * k);
  RingCamera cam(c.intrinsics);
  c.image.rows = o.rows;
  c.image.cols = o.cols;
  c.image.ring_min_px = cam.Radius(o.theta_min_deg * M_PI / 180);
  c.image.ring_max_px = cam.Radius(o.theta_max_deg * M_PI / 180);
  if (!(c.image.ring_max_px > c.image.ring_min_px && c.image.ring_min_px > 0)) {
    throw std::invalid_argument("camera: r(θ) must be positive and increase over the ring");
  }
  const double d = M_PI / 180;
  c.camera_from_lidar.linear() = formats::RotationFromRxRyRz(
      o.from_lidar_rxyz_deg[0] * d, o.from_lidar_rxyz_deg[1] * d, o.from_lidar_rxyz_deg[2] * d);
  c.camera_from_lidar.translation() =
      Eigen::Vector3d(o.from_lidar_t_m[0], o.from_lidar_t_m[1], o.from_lidar_t_m[2]);
  return c;
}

Radiance RenderRadiance(const Scene& scene, const RayCaster& caster,
                        const formats::Calibration& truth, const Eigen::Isometry3d& map_from_camera,
                        const CameraOptions& o) {
  Radiance r;
  r.rows = truth.image.rows;
  r.cols = truth.image.cols;
  r.rgb.assign(size_t(r.rows) * r.cols * 3, 0.f);
  r.face.assign(size_t(r.rows) * r.cols, -1);
  const RingCamera cam(truth.intrinsics);
  const double rho_mid = 0.5 * (truth.image.ring_min_px + truth.image.ring_max_px);
  const double rho_half = 0.5 * (truth.image.ring_max_px - truth.image.ring_min_px);
  const Eigen::Vector3d origin = map_from_camera.translation();
  const double theta_max = o.theta_max_deg * M_PI / 180 + 0.3;
#pragma omp parallel for schedule(dynamic, 8)
  for (int u = 0; u < r.rows; ++u) {
    for (int v = 0; v < r.cols; ++v) {
      const Eigen::Vector2d uv(u, v);
      if (!InRing(truth.image, truth.intrinsics, uv)) continue;
      Eigen::Vector3d ray;
      if (!cam.Unproject(uv, &ray, theta_max)) continue;
      Hit hit;
      if (!caster.Cast(origin, map_from_camera.linear() * ray, &hit)) continue;
      // Lambertian shading: ambient plus the ceiling lights (no shadows, see README).
      double light = o.ambient;
      for (const auto& l : scene.lights) {
        const Eigen::Vector3d to_l = l - hit.point;
        const double dist = to_l.norm();
        const double lambert = std::max(0.0, hit.normal.dot(to_l / dist));
        const double fall = 1.0 / (1.0 + (dist / o.light_falloff_m) * (dist / o.light_falloff_m));
        light += (1 - o.ambient) * lambert * fall * o.light_power;
      }
      const double rho = std::hypot(u - truth.intrinsics.u0, v - truth.intrinsics.v0);
      const double x = (rho - rho_mid) / rho_half;
      const double vig = 1.0 - o.vignetting * x * x;
      const Eigen::Vector3d L = scene.Albedo(hit.face, hit.point) * (light * vig);
      const size_t i = size_t(u) * r.cols + v;
      for (int c = 0; c < 3; ++c) r.rgb[3 * i + c] = float(L[c]);
      r.face[i] = hit.face;
    }
  }
  return r;
}

std::vector<uint8_t> Expose(const Radiance& r, double exposure_us, const CameraOptions& o,
                            uint64_t seed) {
  const int channels = o.mono ? 1 : 3;
  std::vector<uint8_t> out(size_t(r.rows) * r.cols * channels, 0);
  const double gain = exposure_us / o.saturation_us;
  // The gamma curve as the 255 linear values where the 8-bit code steps up: the code of `lin`
  // is the number of steps at or below it, which equals lround(255 · lin^(1/γ)) (monotone)
  // without a pow per channel (a pow was a quarter of a full-size exposure's time).
  std::vector<double> step(255);
  for (int k = 0; k < 255; ++k) step[size_t(k)] = std::pow((k + 0.5) / 255.0, o.gamma);
  // The binary search over the steps (8 unpredictable branches per channel) was a large part
  // of an exposure's time: a table gives, per 1/kBuckets of the linear range, the code at the
  // bucket's lower edge, then at most a step or two up to the exact code (the same result).
  constexpr int kBuckets = 65536;
  std::vector<uint8_t> start(kBuckets + 1);
  for (int b = 0; b <= kBuckets; ++b) {
    start[size_t(b)] =
        uint8_t(std::upper_bound(step.begin(), step.end(), double(b) / kBuckets) - step.begin());
  }
  const auto code = [&](double lin) {  // lin in [0, 1]
    int c = start[size_t(lin * kBuckets)];
    while (c < 255 && step[size_t(c)] <= lin) ++c;
    return uint8_t(c);
  };
#pragma omp parallel for schedule(static)
  for (int u = 0; u < r.rows; ++u) {
    std::mt19937_64 rng(StreamSeed(seed, "row", uint64_t(u)));
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int v = 0; v < r.cols; ++v) {
      const size_t i = size_t(u) * r.cols + v;
      const float* rgb = &r.rgb[3 * i];
      for (int c = 0; c < channels; ++c) {
        const double n = gauss(rng);  // drawn for masked pixels too: keeps the stream aligned
        if (r.face[i] < 0) continue;
        // A monochrome sensor integrates the whole visible band: Rec. 709 luminance weights.
        const double radiance =
            o.mono ? 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2] : double(rgb[c]);
        const double dn = 255.0 * gain * radiance;
        const double sigma =
            std::sqrt(o.read_noise_dn * o.read_noise_dn + o.shot_noise * std::max(dn, 0.0));
        const double lin = std::clamp((dn + sigma * n) / 255.0, 0.0, 1.0);  // clipping
        out[channels * i + c] = code(lin);
      }
    }
  }
  return out;
}

void WritePng(const std::string& path, int rows, int cols, const std::vector<uint8_t>& pixels) {
  const size_t n = size_t(rows) * cols;
  if (pixels.size() != n && pixels.size() != 3 * n) {
    throw std::invalid_argument(path + ": image buffer is neither grey nor RGB of its size");
  }
  cv::Mat img;
  if (pixels.size() == n) {
    img = cv::Mat(rows, cols, CV_8UC1, const_cast<uint8_t*>(pixels.data())).clone();
  } else {
    img = cv::Mat(rows, cols, CV_8UC3);
    for (int u = 0; u < rows; ++u) {
      for (int v = 0; v < cols; ++v) {
        const size_t i = (size_t(u) * cols + v) * 3;
        img.at<cv::Vec3b>(u, v) = cv::Vec3b(pixels[i + 2], pixels[i + 1], pixels[i]);  // BGR
      }
    }
  }
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw std::runtime_error(path + ": PNG encoding failed");
  formats::WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

}  // namespace hm::sim
