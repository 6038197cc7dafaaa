// export on a simulated session (binaries: simulate, ingest, export). TEST FIXTURES, not
// pipeline behaviour: W/calibrate/calibration.yaml is the simulator's truth, and
// W/coarse/{trajectory.tum,map.ply} are made here from the truth trajectory (the frames
// deskewed by it, one pose per frame, first point per 5 cm voxel with its frame index), as
// the calibrate and coarse stages would write them. The session is simulated under uniform
// light (ambient 1, no ceiling lights, no vignetting, exposure at saturation), so that an
// image's DN encodes the albedo and the colour can be compared with the truth albedo:
// CIE76 ΔE in L*a*b* (docs/export.md), truth from the simulator's own scene and textures.
//
// The acceptance figure of issue 9: ≥ 95 % of the visible points within ΔE 10 (uncoloured
// visible points count as misses). 768 × 918 images (the tiny preset's are 256 rows, the
// design's 2048): ~30 s on 2 cores. Misses per material are printed (docs/export.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "formats/calibration.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "sim/config.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"
#include "tests/support/ring_scene.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d PoseAt(const std::vector<formats::StampedPose>& traj, double t) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const formats::StampedPose& p, double s) { return p.stamp < s; });
  if (it == traj.begin()) return it->pose;
  if (it == traj.end()) return traj.back().pose;
  const auto& a = *(it - 1);
  return Interpolate(a.pose, it->pose, (t - a.stamp) / (it->stamp - a.stamp));
}

// The simulated session and the calibrate/coarse fixtures under `dir` (S/ and W/).
void MakeSession(const std::string& dir, const std::vector<std::string>& sets) {
  std::string set_args;
  for (const auto& s : sets) set_args += " --set " + s;
  auto r = test::RunHybridmap("simulate --preset tiny --seed 5 --out " + dir + "/S" + set_args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("ingest --session " + dir + "/S" + " --work " + dir + "/W");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Fixtures for calibrate and coarse, from the truth.
  const formats::Calibration cal = formats::ReadCalibration(dir + "/S/truth/calibration.yaml");
  formats::WriteCalibration(dir + "/W/calibrate/calibration.yaml", cal);
  const auto truth = formats::ReadTum(dir + "/S/truth/trajectory.tum");
  const formats::SessionIndex index = formats::ReadSessionIndex(dir + "/W/ingest/index.json");
  formats::Diagnostics diag;
  const formats::SessionMeta meta = formats::SessionMetaFromYaml(
      formats::LoadYamlFile(dir + "/W/ingest/session.yaml"), "session.yaml", &diag);
  ASSERT_TRUE(diag.ok());
  const auto& g = meta.gimbal;
  const Eigen::Isometry3d base_from_lidar =
      BaseFromLidar(g.base_from_yaw, g.yaw_from_pitch, g.pitch_from_lidar, 0, 0);
  std::vector<formats::StampedPose> traj;
  formats::PointCloud map;
  std::vector<double> frame, intensity;
  std::unordered_map<long long, char> voxels;
  for (const auto& f : index.frames) {
    const formats::PointCloud pcd = formats::ReadPcd(f.path);
    const auto* t = pcd.Find("t");
    const auto* in = pcd.Find("intensity");
    ASSERT_TRUE(t && in) << f.path;
    for (size_t i = 0; i < pcd.size(); ++i) {
      const Eigen::Vector3d p =
          PoseAt(truth, f.stamp + t->values[i]) * base_from_lidar * pcd.xyz[i];
      const Eigen::Vector3d c = (p / 0.05).array().floor();
      const long long key = (static_cast<long long>(c.x()) * 73856093) ^
                            (static_cast<long long>(c.y()) * 19349663) ^
                            (static_cast<long long>(c.z()) * 83492791);
      if (!voxels.emplace(key, 1).second) continue;
      map.xyz.push_back(p);
      frame.push_back(static_cast<double>(traj.size()));
      intensity.push_back(in->values[i]);
    }
    traj.push_back({f.stamp, PoseAt(truth, f.stamp)});
  }
  map.AddField("intensity", formats::ScalarType::kFloat32).values = intensity;
  map.AddField("frame", formats::ScalarType::kInt32).values = frame;
  formats::WriteTum(dir + "/W/coarse/trajectory.tum", traj);
  formats::WritePly(dir + "/W/coarse/map.ply", map);
}

struct MaterialTally {
  size_t visible = 0, uncolored = 0, off = 0;  // off: coloured, ΔE > 10
  // Visible points whose truth colour no camera shows: every seeing camera's ray through the
  // point hits a colour > ΔE 10 from it (a point off its surface by range noise or a mixed
  // return, a poster 1 cm proud of the wall whose noisy points lie nearer the wall). A floor
  // of the misses that no colourization can lift.
  size_t truth_unseen = 0;
};

struct ColourFigures {
  size_t points = 0, visible = 0, colored = 0, good = 0;
  std::map<std::string, MaterialTally> by_material;
};

double DeltaE(const Eigen::Vector3d& a_linear, const Eigen::Vector3d& b_linear) {
  return (test::LabFromLinear(a_linear) - test::LabFromLinear(b_linear)).norm();
}

// Compares W/export/map.ply with the albedo of the simulator's own scene (textures included),
// visibility by ray casting the mesh from each image's true pose.
ColourFigures Measure(const std::string& dir, const std::vector<std::string>& sets) {
  ColourFigures fig;
  const formats::PlyData out = formats::ReadPly(dir + "/W/export/map.ply");
  const formats::Calibration cal = formats::ReadCalibration(dir + "/S/truth/calibration.yaml");
  const auto truth = formats::ReadTum(dir + "/S/truth/trajectory.tum");
  const formats::SessionIndex index = formats::ReadSessionIndex(dir + "/W/ingest/index.json");
  formats::Diagnostics diag;
  const formats::SessionMeta meta = formats::SessionMetaFromYaml(
      formats::LoadYamlFile(dir + "/W/ingest/session.yaml"), "session.yaml", &diag);
  const auto& g = meta.gimbal;
  const Eigen::Isometry3d base_from_lidar =
      BaseFromLidar(g.base_from_yaw, g.yaw_from_pitch, g.pitch_from_lidar, 0, 0);
  const sim::SimOptions so = sim::PresetOptions("tiny", 5, sets);
  sim::Scene scene = sim::BuildScene(so.scene);
  const YAML::Node simy = formats::LoadYamlFile(dir + "/S/truth/sim.yaml");
  scene.Transform(formats::YamlRigid(simy["map_from_building"], "sim.yaml", "map_from_building"));
  const sim::RayCaster caster(scene);
  std::vector<Eigen::Isometry3d> cams;
  for (const auto& im : index.images) {
    cams.push_back(PoseAt(truth, im.stamp) * base_from_lidar * cal.camera_from_lidar.inverse());
  }
  const RingCamera ring(cal.intrinsics);
  const auto* col = out.cloud.Find("colored");
  fig.points = out.cloud.size();
  for (size_t i = 0; i < out.cloud.size(); ++i) {
    const Eigen::Vector3d& p = out.cloud.xyz[i];
    int face = -1;
    caster.Distance(p, &face);
    const Eigen::Vector3d albedo = scene.Albedo(face, p);
    bool seen = false, truth_shown = false;
    for (const auto& c : cams) {
      const Eigen::Vector3d q = c.inverse() * p;
      Eigen::Vector2d uv;
      if (q.norm() > 15 || q.norm() < 0.3 || !ring.Project(q, &uv)) continue;
      const double rho = std::hypot(uv[0] - cal.intrinsics.u0, uv[1] - cal.intrinsics.v0);
      if (rho < cal.image.ring_min_px + 3 || rho > cal.image.ring_max_px - 3) continue;
      sim::Hit hit;
      const Eigen::Vector3d o = c.translation();
      if (caster.Cast(o, p - o, &hit) && hit.range > (p - o).norm() - 0.03) {
        seen = true;
        truth_shown = truth_shown || DeltaE(scene.Albedo(hit.face, hit.point), albedo) <= 10.0;
      }
    }
    if (!seen) continue;
    ++fig.visible;
    MaterialTally& m = fig.by_material[scene.materials[scene.face_material[face]].name];
    ++m.visible;
    m.truth_unseen += !truth_shown;
    if (col->values[i] == 0) {
      ++m.uncolored;
      continue;
    }
    ++fig.colored;
    const uint8_t rgb[3] = {static_cast<uint8_t>(out.cloud.Find("red")->values[i]),
                            static_cast<uint8_t>(out.cloud.Find("green")->values[i]),
                            static_cast<uint8_t>(out.cloud.Find("blue")->values[i])};
    const Eigen::Vector3d lab = test::LabFrom8Bit(rgb, so.camera.gamma);
    const bool good = (lab - test::LabFromLinear(albedo)).norm() <= 10.0;
    fig.good += good;
    m.off += !good;
  }
  return fig;
}

void Print(const ColourFigures& f) {
  std::printf("simulated: %zu points, %zu visible, %zu of them coloured, %.2f %% within dE 10\n",
              f.points, f.visible, f.colored, 100.0 * double(f.good) / double(f.visible));
  size_t unseen = 0;
  for (const auto& [name, m] : f.by_material) {
    const double v = double(m.visible) / 100.0;
    std::printf(
        "  %-14s %6zu visible, misses %5.1f %% (uncoloured %4.1f, dE > 10 %4.1f; truth "
        "colour in no view %4.1f)\n",
        name.c_str(), m.visible, double(m.uncolored + m.off) / v, double(m.uncolored) / v,
        double(m.off) / v, double(m.truth_unseen) / v);
    unseen += m.truth_unseen;
  }
  std::printf("truth colour in no view: %.2f %% of the visible points\n",
              100.0 * double(unseen) / double(f.visible));
}

TEST(SimulateExport, ColourOfVisiblePointsMatchesTheAlbedo) {
  const std::vector<std::string> sets = {"camera.ambient=1",    "camera.light_power=0",
                                         "camera.vignetting=0", "camera.exposure_us=8000",
                                         "camera.rows=768",     "camera.cols=918"};
  test::TempDir d("sim_export");
  MakeSession(d.path(), sets);
  if (HasFatalFailure()) return;
  const auto r = test::RunHybridmap("export --work " + d / "W");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ColourFigures f = Measure(d.path(), sets);
  ASSERT_GT(f.visible, 1000u);
  Print(f);
  EXPECT_GE(double(f.good) / double(f.visible), 0.95);
}

}  // namespace
}  // namespace hm
