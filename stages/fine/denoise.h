// Fine-map denoising: every surface of the fine map is seen many times (seconds per gimbal
// state, several states and stations), each return carrying the scanner's range noise. Each
// point is moved along the normal onto a plane fitted to the returns around it, so the
// deliverable's surface noise drops to the fit's (≈ σ/√n) instead of one return's σ.
//
// Edges, corners and thin structures: one fit per voxel holds up to two planes (RANSAC, then
// the points assigned to the nearer plane and each plane refitted by PCA of its own points),
// so a neighbourhood that straddles an edge is not averaged into a bevel; a point only goes to
// a plane whose front it was seen from (the normal towards the scan's origin), so the two
// faces of a 5 cm slab or a wall do not mix; a point farther than max_shift_sigmas·σ from every
// plane (a third surface, a mixed return) stays where it is. Bound: a point moves only along
// the normal of a plane fitted to one face's points, by at most max_shift_sigmas·σ of its
// range, onto one face's plane or the line where two meet; the returns within ~1 cm of an edge
// keep most of their noise (σ 5.3 mm within 5 cm of the demo's edges vs 1.6 mm flat; issue
// 29's 1.2× is not met, docs/fine.md "Denoising"). Pure algorithm: no files, no YAML.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "stages/common/logging.h"

namespace hm::fine {

struct DenoiseOptions {
  bool enabled;              // project the fine map onto local planes (false: raw returns)
  double range_sigma_0_m;    // the scanner's range noise 1σ at 0 m (the noise model) [m]
  double range_sigma_per_m;  // its growth per metre of range [m/m]
  double voxel_m;            // one local fit (up to two planes) per voxel of this edge [m]
  double radius_sigmas;      // fit radius (tangential) = this × the voxel's mean σ [-]
  double min_radius_m;       // ... but at least this [m]
  double max_radius_m;       // ... and at most this: the reach of an edge's influence [m]
  double inlier_sigmas;      // a return is fitted to a plane within this × its σ [-]
  double max_shift_sigmas;   // a return is moved onto a plane within this × its σ; none that
                             // near: it stays (wider than the fit's band, so that the noise's
                             // tails move too; the facing test keeps a slab's faces apart) [-]
  double max_rms_sigmas;     // a plane is one surface if its inliers' RMS ≤ this × σ [-]
  int min_points;            // a plane needs at least this many inliers [count]
  int max_fit_points;        // points used per fit, a regular stride of the neighbourhood
                             // beyond this (bounds the time on dense floors) [count]
  int ransac_trials;         // plane hypotheses per plane and voxel [count]
  int num_threads;           // OpenMP threads [count]
  bool write_raw;            // the fine stage also writes the raw returns (map_raw.ply)
};

struct DenoiseResult {
  size_t points = 0;            // points in
  size_t projected = 0;         // moved onto a plane of their own voxel
  size_t neighbour = 0;         // ... onto a plane of a neighbouring voxel
  size_t kept_raw = 0;          // no plane within max_shift_sigmas·σ: unchanged
  size_t voxels = 0;            // voxels fitted
  size_t planes = 0;            // planes accepted (one-surface test passed)
  size_t two_plane_voxels = 0;  // voxels holding two planes (edges, corners, thin slabs)
  double mean_shift_m = 0;      // mean |move| of the moved points [m]
  double mean_radius_m = 0;     // mean fit radius [m]
  double mean_fit_points = 0;   // mean inliers per accepted plane [count]
};

// Range noise 1σ of a return at `range_m` [m].
inline double RangeSigma(const DenoiseOptions& o, double range_m) {
  return o.range_sigma_0_m + o.range_sigma_per_m * range_m;
}

// Denoises `points` (map frame) in place. scan_of_point[i] indexes `origins`, the scan
// origins (sensor positions, map frame) the points were seen from. Deterministic: the same
// input gives the same output for any num_threads. With o.enabled false, returns at once and
// leaves the points bit for bit.
DenoiseResult Denoise(const std::vector<Eigen::Vector3d>& origins,
                      const std::vector<int>& scan_of_point, const DenoiseOptions& o,
                      std::vector<Eigen::Vector3d>* points);

// The fine map's hook: scan origins from the scans' poses, point i seen by scan
// scan_id[i] (the map's scan_id field); logs a summary line when `log` is given.
DenoiseResult DenoiseScans(const std::vector<Eigen::Isometry3d>& map_from_lidar,
                           const std::vector<double>& scan_id, const DenoiseOptions& o,
                           std::vector<Eigen::Vector3d>* points, spdlog::logger* log);

// A why for bad option values ("" when fine); FineOptions::Check calls it.
bool CheckDenoise(const DenoiseOptions& o, std::string* why);

}  // namespace hm::fine
