// The plan stage on a simulated tiny session. W/coarse/ is the truth-based TEST FIXTURE of
// plan_fixture.h (not coarse's odometry). The coverage the planner computes in its voxel grid
// is checked against a brute-force ray cast on the true mesh (sim/ray_caster.h, CGAL AABB).
#include "stages/plan/plan.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "formats/manifest.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/stations.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "sim/ray_caster.h"
#include "sim/stations.h"
#include "stages/common/geometry.h"
#include "tests/stage/plan_fixture.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

struct Planned {
  std::unique_ptr<test::TempDir> dir;
  std::string work;
  int plan_exit = -1;
  std::string plan_output;
};

// One simulated session, fixture and plan run for the whole suite (the simulation is slow).
Planned& Shared() {
  static Planned p = [] {
    Planned s;
    s.dir = std::make_unique<test::TempDir>("plan-tiny");
    const std::string S = *s.dir / "S";
    s.work = *s.dir / "W";
    auto r = test::RunHybridmap("simulate --preset tiny --seed 11 --out " + S);
    if (r.exit_code != 0) throw std::runtime_error("simulate: " + r.output);
    r = test::RunHybridmap("ingest --session " + S + " --work " + s.work);
    if (r.exit_code != 0) throw std::runtime_error("ingest: " + r.output);
    test::WriteCoarseFromTruth(s.work, {2, 0.05});
    r = test::RunHybridmap("plan --work " + s.work);
    s.plan_exit = r.exit_code;
    s.plan_output = r.output;
    return s;
  }();
  return p;
}

formats::SessionMeta Meta(const std::string& work) {
  formats::Diagnostics diag;
  const std::string p = work + "/ingest/session.yaml";
  return formats::SessionMetaFromYaml(formats::LoadYamlFile(p), p, &diag);
}

sim::Scene TrueScene(const std::string& work) {
  const formats::PlyData mesh = formats::ReadPly(work + "/../S/truth/scene.ply");
  sim::Scene s;
  s.vertices = mesh.cloud.xyz;
  s.faces = mesh.mesh.faces;
  return s;
}

struct Vp {
  Eigen::Vector3d base;
  double overlap_prev, expected;
};

std::vector<Vp> ReadVps(const std::string& path) {
  std::vector<Vp> out;
  const YAML::Node root = formats::LoadYamlFile(path);
  for (const auto& e : root["viewpoints"]) {
    out.push_back({{e["x"].as<double>(), e["y"].as<double>(), e["z"].as<double>()},
                   e["overlap_with_previous"].as<double>(),
                   e["expected_coverage"].as<double>()});
  }
  return out;
}

TEST(PlanTiny, WritesItsOutputsAndReachesTheTarget) {
  Planned& p = Shared();
  ASSERT_EQ(p.plan_exit, 0) << p.plan_output;
  for (const char* f : {"viewpoints.yaml", "coverage.json", "plan.svg", "samples.ply",
                        "manifest.json", "config.yaml", "log.txt"}) {
    EXPECT_TRUE(fs::exists(p.work + "/plan/" + f)) << f;
  }
  const formats::Manifest m = formats::ReadManifest(p.work + "/plan/manifest.json");
  EXPECT_EQ(m.status, "ok");
  EXPECT_EQ(m.inputs.size(), 3u);
  const auto cov = nlohmann::json::parse(test::ReadText(p.work + "/plan/coverage.json"));
  EXPECT_TRUE(cov["target_reached"].get<bool>()) << cov.dump(2);
  EXPECT_GE(cov["coverage"].get<double>(), 0.95);
  const auto vps = ReadVps(p.work + "/plan/viewpoints.yaml");
  ASSERT_GE(vps.size(), 1u);
  EXPECT_EQ(vps.size(), cov["viewpoints"].get<size_t>());
  // Per-viewpoint gains add up to the coverage.
  int gains = 0;
  for (const auto& v : cov["per_viewpoint"]) gains += v["gain"].get<int>();
  EXPECT_NEAR(double(gains) / cov["samples"].get<int>(), cov["coverage"].get<double>(), 1e-9);
  // The uniform grid reaching the same coverage needs at least as many viewpoints.
  EXPECT_GE(cov["grid_baseline"]["viewpoints"].get<size_t>(), vps.size());
}

TEST(PlanTiny, ViewpointsStandOnFreeFloorInsideTheBuilding) {
  Planned& p = Shared();
  ASSERT_EQ(p.plan_exit, 0) << p.plan_output;
  const sim::Scene scene = TrueScene(p.work);
  const sim::RayCaster caster(scene);
  for (const auto& v : ReadVps(p.work + "/plan/viewpoints.yaml")) {
    // The simulator's own rule for a station: 0.4 m free around the base, inside walls.
    EXPECT_GE(sim::Clearance(caster, v.base), 0.4) << v.base.transpose();
    EXPECT_NEAR(v.base.z(), 0.0, 0.05);  // on the floor (the base stays level at z = 0)
  }
}

// Coverage of the planner's samples recomputed with the true surface (closest mesh point and
// face normal) and exact occlusion by the mesh, for the planned viewpoints.
TEST(PlanTiny, CoverageAgreesWithBruteForceRayCastOnTheTrueMesh) {
  Planned& p = Shared();
  ASSERT_EQ(p.plan_exit, 0) << p.plan_output;
  const sim::Scene scene = TrueScene(p.work);
  const sim::RayCaster caster(scene);
  const formats::SessionMeta meta = Meta(p.work);
  const double centre = (meta.gimbal.base_from_yaw * meta.gimbal.yaw_from_pitch).translation().z();
  const auto opt = DefaultOptions<plan::PlanOptions>("plan");
  const plan::ScannerModel model = opt.planner.scanner;
  const formats::PlyData samples = formats::ReadPly(p.work + "/plan/samples.ply");
  const auto* covered_by = samples.cloud.Find("covered_by");
  ASSERT_NE(covered_by, nullptr);
  const auto vps = ReadVps(p.work + "/plan/viewpoints.yaml");
  int planned = 0, truth = 0, agree = 0, off_surface = 0;
  const int n = int(samples.cloud.size());
  ASSERT_GT(n, 500);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& s = samples.cloud.xyz[size_t(k)];
    int face = -1;
    const double d = caster.Distance(s, &face);
    off_surface += d > 0.1;
    const Eigen::Vector3d nrm = scene.FaceNormal(face);
    const Eigen::Vector3d q =
        s - (s - scene.vertices[size_t(scene.faces[size_t(face)][0])]).dot(nrm) * nrm;
    bool seen = false;
    for (const auto& v : vps) {
      const Eigen::Vector3d o = v.base + Eigen::Vector3d(0, 0, centre);
      if (!plan::GeometryCovers(model, o, q, nrm)) continue;
      sim::Hit h;
      const double dist = (q - o).norm();
      if (caster.Cast(o, q - o, &h) && h.range >= dist - 0.05) {
        seen = true;
        break;
      }
    }
    const bool mine = covered_by->values[size_t(k)] > 0;
    planned += mine;
    truth += seen;
    agree += mine == seen;
  }
  const double share_plan = double(planned) / n, share_truth = double(truth) / n;
  std::printf(
      "samples %d, planned coverage %.4f, brute force %.4f, agreement %.4f, "
      "off surface %d\n",
      n, share_plan, share_truth, double(agree) / n, off_surface);
  EXPECT_LT(off_surface, n / 50);  // samples lie on the true surface (coarse-map fixture)
  EXPECT_NEAR(share_plan, share_truth, 0.03);
  EXPECT_GE(double(agree) / n, 0.92);
}

// Coverage of the ROI's true surface by area: points drawn uniformly on the mesh inside the
// ROI prism, kept when the mobile run saw them (some trajectory pose within the Mid-360's
// -7°..52° elevation, 40 m, unoccluded; surfaces no run could see, e.g. the bottoms of boxes
// on the floor or wall ends inside other walls, cannot be in any coarse map), then covered by
// the plan when one planned scan meets the scanner model with an exact mesh ray.
TEST(PlanTiny, TrueSurfaceCoverageByAreaMatchesThePlannedShare) {
  Planned& p = Shared();
  ASSERT_EQ(p.plan_exit, 0) << p.plan_output;
  const sim::Scene scene = TrueScene(p.work);
  const sim::RayCaster caster(scene);
  const formats::SessionMeta meta = Meta(p.work);
  const auto& g = meta.gimbal;
  const double centre = (g.base_from_yaw * g.yaw_from_pitch).translation().z();
  const Isometry3d base_from_lidar =
      BaseFromLidar(g.base_from_yaw, g.yaw_from_pitch, g.pitch_from_lidar, 0, 0);
  const plan::ScannerModel model = DefaultOptions<plan::PlanOptions>("plan").planner.scanner;
  plan::RoiPrism roi{meta.roi.polygon, meta.roi.z_min, meta.roi.z_max};
  std::vector<Eigen::Vector3d> run;  // mobile-run sensor positions every ~0.5 m
  for (const auto& q : formats::ReadTum(p.work + "/../S/truth/trajectory.tum")) {
    const Eigen::Vector3d o = (q.pose * base_from_lidar).translation();
    if (run.empty() || (o - run.back()).norm() > 0.5) run.push_back(o);
  }
  const auto vps = ReadVps(p.work + "/plan/viewpoints.yaml");
  const auto cov = nlohmann::json::parse(test::ReadText(p.work + "/plan/coverage.json"));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const double per_m2 = 100;
  auto visible = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& q) {
    sim::Hit h;
    return caster.Cast(o, q - o, &h) && h.range >= (q - o).norm() - 0.02;
  };
  double seen_area = 0, covered_area = 0;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const Eigen::Vector3d a = scene.vertices[size_t(scene.faces[f][0])];
    const Eigen::Vector3d e1 = scene.vertices[size_t(scene.faces[f][1])] - a;
    const Eigen::Vector3d e2 = scene.vertices[size_t(scene.faces[f][2])] - a;
    const double area = 0.5 * e1.cross(e2).norm();
    const int m = int(std::ceil(area * per_m2));
    const Eigen::Vector3d nrm = scene.FaceNormal(int(f));
    for (int i = 0; i < m; ++i) {
      double s = u(rng), t = u(rng);
      if (s + t > 1) s = 1 - s, t = 1 - t;
      const Eigen::Vector3d q = a + s * e1 + t * e2 + 1e-4 * nrm;
      if (!roi.Contains(q)) continue;
      bool seen = false;
      for (const auto& o : run) {
        const Eigen::Vector3d d = q - o;
        const double el = std::asin(d.z() / d.norm()) * 180 / M_PI;
        if (el < -7 || el > 52 || d.norm() > 40) continue;
        if (visible(o, q)) {
          seen = true;
          break;
        }
      }
      if (!seen) continue;
      seen_area += area / m;
      for (const auto& v : vps) {
        const Eigen::Vector3d o = v.base + Eigen::Vector3d(0, 0, centre);
        if (plan::GeometryCovers(model, o, q, nrm) && visible(o, q)) {
          covered_area += area / m;
          break;
        }
      }
    }
  }
  ASSERT_GT(seen_area, 50.0);  // m²: the room's walls, floor, ceiling and furniture
  const double share = covered_area / seen_area;
  std::printf(
      "ROI surface seen by the run %.1f m2, covered by the plan %.1f m2 (%.4f), planned "
      "share of samples %.4f\n",
      seen_area, covered_area, share, cov["coverage"].get<double>());
  EXPECT_NEAR(share, cov["coverage"].get<double>(), 0.05);
}

// The loop coarse → plan → stationary scans: the simulator takes the plan's viewpoints as its
// stations (short states to keep the test quick; the scan content is not what is tested).
TEST(PlanTiny, SimulatorAcceptsThePlannedViewpoints) {
  Planned& p = Shared();
  ASSERT_EQ(p.plan_exit, 0) << p.plan_output;
  const std::string out = *p.dir / "S2";
  auto r =
      test::RunHybridmap("simulate --preset tiny --seed 11 --out " + out + " --stations " + p.work +
                         "/plan/viewpoints.yaml" + " --set station.state_s=0.2 --set tls.count=0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto vps = ReadVps(p.work + "/plan/viewpoints.yaml");
  const std::vector<formats::StationPoses> st = formats::ReadStations(out + "/truth/stations.yaml");
  ASSERT_EQ(st.size(), vps.size());
  for (size_t i = 0; i < vps.size(); ++i) {
    EXPECT_NEAR(st[i].map_from_base.translation().x(), vps[i].base.x(), 1e-6);
    EXPECT_NEAR(st[i].map_from_base.translation().y(), vps[i].base.y(), 1e-6);
  }
}

}  // namespace
}  // namespace hm
