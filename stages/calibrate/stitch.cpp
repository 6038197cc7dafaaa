// Stitching the gimbal-state clouds of the calibration station: the gimbal kinematics give
// each state's pose; GICP refines it. PCL's GICP stands in until the project's own
// (stages/common/gicp.h, the fine issue) lands: only AlignGicp() below touches it.
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "stages/calibrate/core.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr Downsample(const std::vector<Eigen::Vector3f>& xyz, const Eigen::Isometry3d& T,
                      double voxel_m) {
  Cloud::Ptr c(new Cloud);
  c->reserve(xyz.size());
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (const auto& p : xyz) {
    const Eigen::Vector3f q = Tf * p;
    c->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(c);
  vg.setLeafSize(float(voxel_m), float(voxel_m), float(voxel_m));
  vg.filter(*out);
  return out;
}

// target_from_source refinement of `guess` (source already expressed by guess).
Eigen::Isometry3d AlignGicp(const Cloud::Ptr& source, const Cloud::Ptr& target,
                            const StitchOptions& o, bool* converged) {
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setInputSource(source);
  gicp.setInputTarget(target);
  gicp.setMaxCorrespondenceDistance(o.max_correspondence_m);
  gicp.setMaximumIterations(o.max_iterations);
  gicp.setTransformationEpsilon(1e-8);
  Cloud aligned;
  gicp.align(aligned);
  *converged = gicp.hasConverged();
  Eigen::Isometry3d delta;
  delta.matrix() = gicp.getFinalTransformation().cast<double>();
  return delta;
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
  Cloud::Ptr placed(new Cloud);
  for (size_t k = 0; k < n; ++k) {
    const size_t i = order[k];
    const Eigen::Isometry3d prior = ref_from_base * states[i].base_from_lidar;
    Eigen::Isometry3d pose = prior;
    if (k > 0) {
      Cloud::Ptr src = Downsample(states[i].xyz, prior, o.voxel_m);
      bool ok = false;
      const Eigen::Isometry3d delta = AlignGicp(src, placed, o, &ok);
      pose = delta * prior;
      res.converged[i] = ok;
      res.correction_deg[i] = RotationAngle(pose, prior) * 180.0 / M_PI;
    }
    res.ref_from_state[i] = pose;
    Cloud::Ptr mine = Downsample(states[i].xyz, pose, o.voxel_m);
    *placed += *mine;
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
