// The ring image shows what its pixels' rays hit: points found by casting rays from the
// camera, projected with the forward model Π (RingCamera::Project, not the renderer's
// Unproject), land on pixels of the same material whose colour is that surface's albedo.
#include "sim/camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sim/config.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "stages/common/camera_model.h"

namespace hm::sim {
namespace {

TEST(Camera, PixelsShowTheAlbedoOfTheSurfaceTheirRayHits) {
  const Scene scene = BuildScene(DefaultSimOptions().scene);
  const RayCaster caster(scene);
  CameraOptions o = DefaultSimOptions().camera;
  o.rows = 512;
  o.cols = 612;
  o.read_noise_dn = o.shot_noise = 0;  // noise-free so that colour ratios are exact up to 8 bits
  o.vignetting = 0.35;
  formats::Calibration cal = NominalCalibration(o);
  cal.intrinsics.u0 += 3.2;  // a non-trivial truth, as the simulator makes
  cal.intrinsics.c = 1.001;
  cal.intrinsics.d = 0.0015;
  const Room& r = scene.rooms[0];
  Eigen::Isometry3d map_from_camera = Eigen::Isometry3d::Identity();
  map_from_camera.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  map_from_camera.translation() = Eigen::Vector3d(0.5 * (r.x0 + r.x1), r.y0 + 2.0, 0.8);
  const Radiance rad = RenderRadiance(scene, caster, cal, map_from_camera, o);
  const double exposure = 0.4 * o.exposure_us;  // dark enough that nothing clips
  const auto img = Expose(rad, exposure, o, 1);
  const RingCamera cam(cal.intrinsics);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> uz(-0.45, 0.45), ua(-M_PI, M_PI);
  int tried = 0, same_material = 0, colour_checked = 0, colour_ok = 0;
  for (int i = 0; i < 4000; ++i) {
    const double z = uz(rng), a = ua(rng);  // directions within θ ∈ ~[63°, 117°]
    const Eigen::Vector3d d_cam(std::sqrt(1 - z * z) * std::cos(a),
                                std::sqrt(1 - z * z) * std::sin(a), z);
    Hit h;
    if (!caster.Cast(map_from_camera.translation(), map_from_camera.linear() * d_cam, &h)) continue;
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project(map_from_camera.inverse() * h.point, &uv));
    if (!InRing(cal.image, cal.intrinsics, uv)) continue;
    const int u = int(std::lround(uv[0])), v = int(std::lround(uv[1]));
    const size_t px = size_t(u) * rad.cols + v;
    ++tried;
    if (rad.face[px] < 0) continue;
    if (scene.face_material[rad.face[px]] != scene.face_material[h.face]) continue;
    ++same_material;
    // Linear colour ratios of the pixel against the albedo at the hit: shading and
    // vignetting are grey, so only the surface's colour survives.
    const Eigen::Vector3d alb = scene.Albedo(h.face, h.point);
    Eigen::Vector3d lin;
    for (int c = 0; c < 3; ++c) lin[c] = std::pow(img[3 * px + c] / 255.0, o.gamma);
    if (lin.minCoeff() < 0.02 || alb.minCoeff() < 0.05) continue;  // too dark for 8-bit ratios
    ++colour_checked;
    const Eigen::Vector3d chroma_px = lin / lin.sum(), chroma_alb = alb / alb.sum();
    if ((chroma_px - chroma_alb).cwiseAbs().maxCoeff() < 0.02) ++colour_ok;
  }
  ASSERT_GT(tried, 2000);
  // Pixels next to an edge may see the neighbour: a few percent, no more.
  EXPECT_GT(same_material, 0.95 * tried);
  ASSERT_GT(colour_checked, 1000);
  EXPECT_GT(colour_ok, 0.9 * colour_checked);
}

// Expose's gamma table gives the codes of the direct formula lround(255 · lin^(1/γ)).
TEST(Camera, GammaTableMatchesTheDirectFormula) {
  CameraOptions o = DefaultSimOptions().camera;
  o.read_noise_dn = o.shot_noise = 0;
  Radiance r;
  r.rows = 1;
  r.cols = 200000;
  r.rgb.resize(size_t(3 * r.cols));
  r.face.assign(size_t(r.cols), 0);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1.05);  // past saturation too
  for (auto& v : r.rgb) v = float(u(rng));
  const auto img = Expose(r, o.saturation_us, o, 3);  // gain 1: dn = 255 · radiance
  for (size_t i = 0; i < r.rgb.size(); ++i) {
    const double lin = std::clamp(255.0 * double(r.rgb[i]) / 255.0, 0.0, 1.0);  // as Expose
    ASSERT_EQ(int(img[i]), int(std::lround(255.0 * std::pow(lin, 1.0 / o.gamma)))) << lin;
  }
}

TEST(Camera, BracketsClipAtBothEnds) {
  const Scene scene = BuildScene(DefaultSimOptions().scene);
  const RayCaster caster(scene);
  CameraOptions o = DefaultSimOptions().camera;
  o.rows = 128;
  o.cols = 153;
  const formats::Calibration cal = NominalCalibration(o);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(3, 2, 0.8);
  const Radiance rad = RenderRadiance(scene, caster, cal, pose, o);
  auto clipped = [&](double factor, int value) {
    const auto img = Expose(rad, o.exposure_us * factor, o, 2);
    int n = 0, valid = 0;
    for (size_t i = 0; i < rad.face.size(); ++i) {
      if (rad.face[i] < 0) continue;
      ++valid;
      for (int c = 0; c < 3; ++c) n += img[3 * i + c] == value;
    }
    return double(n) / (3.0 * valid);
  };
  auto dark = [&](double factor) {
    const auto img = Expose(rad, o.exposure_us * factor, o, 2);
    int n = 0, valid = 0;
    for (size_t i = 0; i < rad.face.size(); ++i) {
      if (rad.face[i] < 0) continue;
      ++valid;
      for (int c = 0; c < 3; ++c) n += img[3 * i + c] < 20;
    }
    return double(n) / (3.0 * valid);
  };
  // The long exposure saturates a good part of the ring, the middle one hardly any; the short
  // one crushes the dark surfaces: no single exposure holds the scene, fusion matters.
  EXPECT_GT(clipped(4.0, 255), 0.2);
  EXPECT_LT(clipped(1.0, 255), 0.02);
  EXPECT_GT(dark(0.25), 3.0 * dark(1.0));
  // No pixel outside the ring is lit.
  const auto img = Expose(rad, o.exposure_us, o, 2);
  for (size_t i = 0; i < rad.face.size(); ++i) {
    if (rad.face[i] < 0) {
      ASSERT_EQ(img[3 * i], 0);
    }
  }
}

// Pixel noise: read noise and shot noise add in variance, σ² = read² + shot · DN (linear DN),
// on top of the 1/12 DN² of 8-bit rounding; the mean stays the signal. Each channel of each
// pixel draws its own sample, and masked pixels stay 0.
TEST(Camera, ExposureNoiseHasTheModelledMeanAndSpread) {
  CameraOptions o = DefaultSimOptions().camera;
  o.gamma = 1.0;  // linear codes: DN = round(255 · value)
  o.read_noise_dn = 2.0;
  o.shot_noise = 0.5;
  Radiance r;
  r.rows = 300;
  r.cols = 400;
  const double signal_dn = 100;
  r.rgb.assign(size_t(r.rows) * r.cols * 3, float(signal_dn / 255.0));
  r.face.assign(size_t(r.rows) * r.cols, 0);
  r.face[0] = -1;                                     // one masked pixel
  const auto img = Expose(r, o.saturation_us, o, 5);  // gain 1
  double sum = 0, sq = 0, pairs = 0;
  size_t n = 0;
  for (size_t i = 1; i < r.face.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = img[3 * i + c] - signal_dn;
      sum += d;
      sq += d * d;
      ++n;
    }
    pairs += (img[3 * i] - signal_dn) * (img[3 * i + 1] - signal_dn);
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  const double expected = o.read_noise_dn * o.read_noise_dn + o.shot_noise * signal_dn + 1 / 12.0;
  EXPECT_NEAR(mean, 0.0, 0.05);             // σ/√n ≈ 0.01 DN
  EXPECT_NEAR(var / expected, 1.0, 0.015);  // sampling error of a variance ≈ √(2/n) = 0.4 %
  EXPECT_NEAR(pairs / (n / 3) / expected, 0.0, 0.02);  // channels are independent
  EXPECT_EQ(img[0], 0);
  EXPECT_EQ(img[1], 0);
  EXPECT_EQ(img[2], 0);
}

}  // namespace
}  // namespace hm::sim
