#include "tests/stage/plan_fixture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "formats/atomic_file.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "stages/common/geometry.h"

namespace hm::test {
namespace {

Eigen::Isometry3d PoseAt(const std::vector<formats::StampedPose>& traj, double t) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const formats::StampedPose& p, double s) { return p.stamp < s; });
  if (it == traj.begin()) return traj.front().pose;
  if (it == traj.end()) return traj.back().pose;
  const auto& b = *it;
  const auto& a = *(it - 1);
  return Interpolate(a.pose, b.pose, (t - a.stamp) / (b.stamp - a.stamp));
}

}  // namespace

size_t WriteCoarseFromTruth(const std::string& work_dir, const CoarseFixtureOptions& o) {
  const formats::SessionIndex idx = formats::ReadSessionIndex(work_dir + "/ingest/index.json");
  if (!idx.has_truth) throw std::runtime_error("fixture: the session has no truth/");
  formats::Diagnostics diag;
  const std::string sy = work_dir + "/ingest/session.yaml";
  const formats::SessionMeta meta =
      formats::SessionMetaFromYaml(formats::LoadYamlFile(sy), sy, &diag);
  const auto& g = meta.gimbal;
  const Isometry3d base_from_lidar =
      BaseFromLidar(g.base_from_yaw, g.yaw_from_pitch, g.pitch_from_lidar, 0, 0);
  const auto truth = formats::ReadTum(idx.truth_dir + "/trajectory.tum");
  std::vector<formats::StampedPose> out_traj;
  formats::PointCloud map;
  std::vector<double> intensity, frame_row;
  std::map<std::tuple<long, long, long>, bool> seen;
  for (size_t f = 0; f < idx.frames.size(); f += size_t(o.frame_step)) {
    const auto& fr = idx.frames[f];
    const formats::PointCloud pcd = formats::ReadPcd(fr.path);
    const formats::ScalarField* t = pcd.Find("t");
    const formats::ScalarField* in = pcd.Find("intensity");
    if (t == nullptr) throw std::runtime_error("fixture: " + fr.path + " has no t");
    const double t_end = fr.stamp + fr.t_max;
    const int row = int(out_traj.size());
    out_traj.push_back({t_end, PoseAt(truth, t_end)});
    for (size_t k = 0; k < pcd.size(); ++k) {
      const Eigen::Vector3d p =
          PoseAt(truth, fr.stamp + t->values[k]) * (base_from_lidar * pcd.xyz[k]);
      const auto key =
          std::make_tuple(long(std::floor(p.x() / o.voxel_m)), long(std::floor(p.y() / o.voxel_m)),
                          long(std::floor(p.z() / o.voxel_m)));
      if (!seen.emplace(key, true).second) continue;
      map.xyz.push_back(p);
      intensity.push_back(in ? in->values[k] : 0.0);
      frame_row.push_back(row);
    }
  }
  map.AddField("intensity", formats::ScalarType::kFloat32).values = intensity;
  map.AddField("frame", formats::ScalarType::kInt32).values = frame_row;
  formats::MakeDirs(work_dir + "/coarse");
  formats::WriteTum(work_dir + "/coarse/trajectory.tum", out_traj);
  formats::WritePly(work_dir + "/coarse/map.ply", map);
  return map.size();
}

}  // namespace hm::test
