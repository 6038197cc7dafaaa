// Livox Mid-360 model: a non-repetitive scan pattern, per-point time, motion distortion,
// range and angular noise, reflectivity-dependent range limits, a Lambertian 905 nm
// intensity with retro-reflectors above 150, specular dropouts and mixed returns at depth
// edges (sim/README.md "LiDAR" has the equations and the coverage-vs-time figures).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/ray_caster.h"
#include "sim/scene.h"

namespace hm::sim {

struct LidarOptions {
  double points_per_s;       // emitted pulses per second [1/s]
  double frame_rate_hz;      // mobile-run frames per second [Hz]
  int channels;              // lasers sweeping in parallel, offset in azimuth
  double revolutions_hz;     // azimuth turns per second of the pattern [Hz]
  double sweeps_per_rev;     // elevation sweeps (triangle wave) per turn; irrational
                             // so that the pattern never repeats
  double fov_min_deg;        // lowest elevation [deg]
  double fov_max_deg;        // highest elevation [deg]
  double range_min_m;        // blind zone [m]
  double range_max_10_m;     // detection range at 10 % reflectivity [m]
  double range_max_80_m;     // detection range at 80 % reflectivity [m]
  double range_sigma_0_m;    // range noise 1σ at 0 m [m]
  double range_sigma_per_m;  // growth of the range noise 1σ per metre [m/m]
  double angle_sigma_deg;    // beam direction noise 1σ per axis [deg]
  double divergence_deg;     // beam footprint (full angle) probed for mixed returns [deg]
  double mixed_gap_m;        // a footprint spanning a larger depth step may mix [m]
  double mixed_prob;         // probability that such a footprint gives a mixed range [0, 1]
  double intensity_sigma;    // reflectivity noise 1σ [0–255 units]
};

// Unit direction (lidar frame) of pulse k; pulse k fires at k / points_per_s after the
// pattern's origin (the session start).
Eigen::Vector3d PatternDirection(const LidarOptions& o, long long k);

struct LidarPoint {
  Eigen::Vector3d xyz;   // lidar frame at the pulse's time [m]
  double t = 0;          // session time of the pulse [s]
  double intensity = 0;  // reflectivity 0–255
  // Truth kept for tests and statistics (not written to the session).
  double true_range = 0;  // range the pulse really travelled to the first surface [m]
  int face = -1;          // face it hit
  bool mixed = false;     // a mixed return at a depth edge
};

// Simulates pulses k0 … k1−1. map_from_lidar(t) gives the sensor pose at session time t
// (pulse time k/rate + t_pattern0). rng_seed makes the span's noise reproducible on its own,
// so spans can run on any thread in any order.
std::vector<LidarPoint> SimulateLidar(
    const Scene& scene, const RayCaster& caster, const LidarOptions& o,
    const std::function<Eigen::Isometry3d(double)>& map_from_lidar, long long k0, long long k1,
    double t_pattern0, uint64_t rng_seed);

// 1σ range noise at range r [m].
inline double RangeSigma(const LidarOptions& o, double r) {
  return o.range_sigma_0_m + o.range_sigma_per_m * r;
}

// Fraction of the FoV covered after integrating `seconds` from pulse 0: the FoV is split into
// cells of cell_deg × cell_deg (azimuth × elevation) and a cell counts once any pulse hits it.
double PatternCoverage(const LidarOptions& o, double seconds, double cell_deg);

}  // namespace hm::sim
