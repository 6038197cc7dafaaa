// Ring-camera rendering: one ray per pixel through the inverse of the paper's model Π(·;Θ)
// (RingCamera::Unproject), shaded albedo, vignetting, sensor noise and bracketed exposures
// with clipping (sim/README.md "Camera").
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/calibration.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"

namespace hm::sim {

struct CameraOptions {
  int rows;                  // image rows (u) [px]
  int cols;                  // image columns (v) [px]
  std::vector<double> a_px;  // r(θ) coefficients at 2048 rows, scaled by
                             // rows/2048 [px, px/rad, px/rad²]
  double theta_min_deg;      // inner edge of the ring mask, from the optical axis [deg]
  double theta_max_deg;      // outer edge [deg]
  std::vector<double> from_lidar_rxyz_deg;  // camera_from_lidar rotation,
                                            // R = Rz·Ry·Rx [deg]
  std::vector<double> from_lidar_t_m;       // camera_from_lidar translation [m]
  double exposure_us;                       // exposure of the middle bracket [µs]
  double saturation_us;         // exposure that saturates a white surface in full light [µs]
  std::vector<double> bracket;  // exposure factors of a bracket (3–5)
  double period_s;              // image interval during the mobile run [s]
  double ambient;               // share of light that is ambient (no direction) [0, 1]
  double light_falloff_m;       // distance at which a ceiling light's power halves [m]
  double light_power;           // a ceiling light's irradiance at 0 m over the ambient's [-]
  double vignetting;            // brightness loss at the ring's edges [0, 1]
  double read_noise_dn;         // read noise 1σ [DN, 8-bit linear]
  double shot_noise;            // shot-noise variance per DN of signal [DN]
  double gamma;                 // encoding gamma of the 8-bit output
  bool mono;                    // monochrome sensor: one channel, the luminance of the radiance
};

// Nominal (design) calibration of the rig for these options: intrinsics scaled to the image
// size, centre at the image centre, the ring mask, camera_from_lidar from the options.
formats::Calibration NominalCalibration(const CameraOptions& o);

// Linear irradiance image (vignetting included, before exposure) with the face each pixel's
// ray hit (−1 outside the ring).
struct Radiance {
  int rows = 0, cols = 0;
  std::vector<float> rgb;  // 3 per pixel, row-major
  std::vector<int> face;   // 1 per pixel
};

Radiance RenderRadiance(const Scene& scene, const RayCaster& caster,
                        const formats::Calibration& truth, const Eigen::Isometry3d& map_from_camera,
                        const CameraOptions& o);
// 8-bit RGB (interleaved, row-major) for one exposure, or with `o.mono` one grey channel
// (Rec. 709 luminance of the linear radiance, noise drawn once per pixel); noise from the
// stream `seed`.
std::vector<uint8_t> Expose(const Radiance& r, double exposure_us, const CameraOptions& o,
                            uint64_t seed);
// PNG via OpenCV, written atomically: RGB when `pixels` holds 3 values per pixel, 8-bit grey
// when it holds one.
void WritePng(const std::string& path, int rows, int cols, const std::vector<uint8_t>& pixels);

}  // namespace hm::sim
