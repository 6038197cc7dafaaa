// Stitching the gimbal-state clouds of the calibration station: the gimbal kinematics give
// each state's pose; the project's GICP (stages/common/gicp.h) refines it, each state against
// the union of those already placed.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "stages/calibrate/core.h"
#include "stages/common/geometry.h"
#include "stages/common/gicp.h"

namespace hm::calibrate {
namespace {

std::vector<Eigen::Vector3d> Downsample(const std::vector<Eigen::Vector3f>& xyz,
                                        const Eigen::Isometry3d& T, double voxel_m) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(xyz.size());
  for (const auto& x : xyz) p.push_back(T * x.cast<double>());
  return VoxelDownsample(p, voxel_m);
}

GicpOptions ToGicp(const StitchOptions& o) {
  GicpOptions g{};
  g.factor = GicpFactor::kGicp;
  g.max_iterations = o.max_iterations;
  g.max_correspondence_distance_m = o.max_correspondence_m;
  g.num_neighbors = o.num_neighbors;
  g.covariance_epsilon = o.covariance_epsilon;
  g.rotation_epsilon_rad = o.rotation_epsilon_rad;
  g.translation_epsilon_m = o.translation_epsilon_m;
  g.damping = 0;
  g.robust_kernel = RobustKernel::kNone;
  g.robust_kernel_width_m = 0;
  g.min_inliers = o.min_inliers;
  g.num_threads = std::max(1, omp_get_max_threads());
  return g;
}

}  // namespace

StitchResult StitchStates(const std::vector<StateCloud>& states, int reference,
                          const StitchOptions& o) {
  if (reference < 0 || reference >= int(states.size())) {
    throw std::invalid_argument("stitch: reference state out of range");
  }
  const size_t n = states.size();
  StitchResult res;
  res.ref_from_state.assign(n, Eigen::Isometry3d::Identity());
  res.correction_deg.assign(n, 0.0);
  res.converged.assign(n, true);
  const Eigen::Isometry3d ref_from_base = states[size_t(reference)].base_from_lidar.inverse();
  // Nearest states (by the rotation between gimbal poses) first, so that each new state
  // overlaps what is already placed.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> angle(n);
  for (size_t i = 0; i < n; ++i) {
    angle[i] = RotationAngle(states[i].base_from_lidar, states[size_t(reference)].base_from_lidar);
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (a == size_t(reference) || b == size_t(reference)) return a == size_t(reference);
    return angle[a] < angle[b];
  });
  const GicpOptions gopt = ToGicp(o);
  std::string why;
  if (!gopt.Check(&why)) throw std::invalid_argument("stitch: " + why);
  std::vector<Eigen::Vector3d> placed;
  for (size_t k = 0; k < n; ++k) {
    const size_t i = order[k];
    const Eigen::Isometry3d prior = ref_from_base * states[i].base_from_lidar;
    Eigen::Isometry3d pose = prior;
    if (k > 0) {
      const GicpCloud target(placed, gopt);
      const GicpCloud source(Downsample(states[i].xyz, Eigen::Isometry3d::Identity(), o.voxel_m),
                             gopt);
      const GicpResult r = AlignGicp(target, source, prior, gopt);
      pose = r.target_from_source;
      res.converged[i] = r.converged;
      res.correction_deg[i] = RotationAngle(pose, prior) / kDeg;
    }
    res.ref_from_state[i] = pose;
    const auto mine = Downsample(states[i].xyz, pose, o.voxel_m);
    placed.insert(placed.end(), mine.begin(), mine.end());
  }
  size_t total = 0;
  for (const auto& s : states) total += s.xyz.size();
  res.xyz.reserve(total);
  res.intensity.reserve(total);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3f T = res.ref_from_state[i].cast<float>();
    for (size_t j = 0; j < states[i].xyz.size(); ++j) {
      res.xyz.push_back(T * states[i].xyz[j]);
      res.intensity.push_back(states[i].intensity[j]);
    }
  }
  return res;
}

}  // namespace hm::calibrate
