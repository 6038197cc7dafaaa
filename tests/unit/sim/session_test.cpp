// `simulate` end to end on a shrunken tiny preset: the same seed gives identical files (also
// with a different thread count), the session reads back with formats/, the truth is
// consistent with the data (station scans and TLS points on the truth mesh), and bad
// requests fail with the documented exit codes and leave nothing behind.
#include "formats/session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "formats/atomic_file.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/stations.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "sim/simulate.h"
#include "stages/common/geometry.h"

namespace hm::sim {
namespace {

namespace fs = std::filesystem;

// Small but complete: every part of the session is produced.
const std::vector<std::string> kSmall = {"--preset", "tiny",
                                         "--set",    "lidar.points_per_s=20000",
                                         "--set",    "camera.rows=64",
                                         "--set",    "camera.cols=76",
                                         "--set",    "tls.step_deg=2",
                                         "--set",    "station.state_s=0.5",
                                         "--set",    "robot.path_length_m=10"};

int Simulate(std::vector<std::string> args) {
  args.insert(args.begin(), "simulate");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunSimulate(int(argv.size()), argv.data());
}

std::vector<std::string> With(std::vector<std::string> extra) {
  std::vector<std::string> a = kSmall;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

fs::path Root() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("hm_sim_test_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return root;
}

// Removes this process's sessions when the tests end (they are ~10 MB each).
class CleanUp : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(Root(), ec);
  }
};
const auto* const kCleanUp = ::testing::AddGlobalTestEnvironment(new CleanUp);

// The reference session, made once.
const fs::path& Session() {
  static const fs::path s = [] {
    const fs::path p = Root() / "seed7";
    EXPECT_EQ(Simulate(With({"--seed", "7", "--out", p.string(), "--threads", "1"})), 0);
    return p;
  }();
  return s;
}

std::map<std::string, std::string> Files(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file())
      out[fs::relative(e.path(), root).string()] = formats::ReadFile(e.path().string());
  }
  return out;
}

Scene MeshScene(const fs::path& ply) {
  const formats::PlyData d = formats::ReadPly(ply.string());
  Scene s;
  s.vertices = d.mesh.vertices.empty() ? d.cloud.xyz : d.mesh.vertices;
  s.faces = d.mesh.faces;
  s.face_material.assign(s.faces.size(), 0);
  s.materials.resize(1);
  return s;
}

TEST(Session, SameSeedGivesIdenticalFilesWhateverTheThreads) {
  const fs::path again = Root() / "seed7_again";
  ASSERT_EQ(Simulate(With({"--seed", "7", "--out", again.string(), "--threads", "2"})), 0);
  const auto a = Files(Session()), b = Files(again);
  ASSERT_GT(a.size(), 20u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between two runs with seed 7";
  }
  const fs::path other = Root() / "seed8";
  ASSERT_EQ(Simulate(With({"--seed", "8", "--out", other.string()})), 0);
  const auto c = Files(other);
  EXPECT_NE(a.at("lidar/frames/000010.pcd"), c.at("lidar/frames/000010.pcd"));
  EXPECT_NE(a.at("truth/calibration.yaml"), c.at("truth/calibration.yaml"));
}

// make demo's two steps: the run alone, then the same run with stations reusing its files,
// give the very bytes of one full simulation.
TEST(Session, MobileRunTakenFromAnEarlierSimulationGivesTheSameFiles) {
  const fs::path mobile = Root() / "seed7_mobile", full = Root() / "seed7_reused";
  ASSERT_EQ(Simulate(With({"--seed", "7", "--out", mobile.string(), "--set", "station.count=0",
                           "--set", "tls.count=0"})),
            0);
  ASSERT_EQ(
      Simulate(With({"--seed", "7", "--out", full.string(), "--mobile-from", mobile.string()})), 0);
  const auto a = Files(Session()), b = Files(full);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs from the full simulation";
  }
  // Not the same run: refused before anything is written.
  const fs::path bad = Root() / "seed8_reused";
  EXPECT_EQ(
      Simulate(With({"--seed", "8", "--out", bad.string(), "--mobile-from", mobile.string()})), 2);
  EXPECT_EQ(Simulate(With({"--seed", "7", "--out", bad.string(), "--mobile-from", mobile.string(),
                           "--set", "lidar.range_sigma_0_m=0.02"})),
            2);
  EXPECT_EQ(
      Simulate(With({"--seed", "7", "--out", bad.string(), "--mobile-from", Session().string()})),
      2);  // it has stations
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Session, ReadsBackWithTheFormatsLibrary) {
  const fs::path s = Session();
  formats::Diagnostics diag;
  const formats::SessionMeta m = formats::SessionMetaFromYaml(
      formats::LoadYamlFile((s / "session.yaml").string()), "session.yaml", &diag);
  for (const auto& p : diag.problems()) ADD_FAILURE() << p.ToString();
  EXPECT_EQ(m.imu.acc_unit, "g");
  EXPECT_TRUE(m.roi.present);
  EXPECT_TRUE(m.calibration.present);
  const formats::PointCloud f = formats::ReadPcd((s / "lidar/frames/000005.pcd").string());
  ASSERT_GT(f.size(), 1000u);
  const auto* t = f.Find("t");
  ASSERT_NE(t, nullptr);
  ASSERT_NE(f.Find("intensity"), nullptr);
  for (double v : t->values) {
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 0.1);
  }
  const auto traj = formats::ReadTum((s / "truth/trajectory.tum").string());
  EXPECT_TRUE(
      traj.front().pose.isApprox(Eigen::Isometry3d::Identity(), 1e-9));  // map = base at start
}

TEST(Session, StationTruthIsConsistentWithTheScansAndTheMesh) {
  const fs::path s = Session();
  formats::Diagnostics diag;
  const formats::SessionMeta m = formats::SessionMetaFromYaml(
      formats::LoadYamlFile((s / "session.yaml").string()), "session.yaml", &diag);
  const Scene mesh = MeshScene(s / "truth/scene.ply");
  const RayCaster caster(mesh);
  const std::vector<formats::StationPoses> st =
      formats::ReadStations((s / "truth/stations.yaml").string());
  ASSERT_EQ(st.size(), 2u);
  for (const formats::StationPoses& station : st) {
    const Eigen::Isometry3d& map_from_base = station.map_from_base;
    for (const formats::StationStatePose& state : station.states) {
      const double pitch = state.pitch_deg, yaw = state.yaw_deg;
      const Eigen::Isometry3d& mfl = state.map_from_lidar;
      // FRAMES.md kinematics with the rig of session.yaml and the true angles.
      const Eigen::Isometry3d expect =
          map_from_base * BaseFromLidar(m.gimbal.base_from_yaw, m.gimbal.yaw_from_pitch,
                                        m.gimbal.pitch_from_lidar, pitch * M_PI / 180,
                                        yaw * M_PI / 180);
      EXPECT_TRUE(mfl.isApprox(expect, 1e-9));
      const std::string file =
          "stations/" + station.id + "/scans/state_0" + std::to_string(state.state) + ".pcd";
      const formats::PointCloud c = formats::ReadPcd((s / file).string());
      int far = 0;
      for (const auto& p : c.xyz) far += caster.Distance(mfl * p) > 0.15;
      // 15 cm ≫ noise (≤ 2 cm at 10 m, 0.1° ≈ 1.7 cm at 10 m); only mixed returns exceed it.
      EXPECT_LT(far, int(0.02 * c.size())) << file;
    }
  }
}

TEST(Session, TlsPointsLieOnTheMeshThroughTheTrueTransform) {
  const fs::path s = Session();
  std::ifstream in(s / "truth/tls_from_map.txt");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
  Eigen::Isometry3d tls_from_map(M);
  const Scene mesh = MeshScene(s / "truth/scene.ply");
  const RayCaster caster(mesh);
  const formats::PlyData d = formats::ReadPly((s / "tls/scan_01.ply").string());
  ASSERT_GT(d.cloud.size(), 5000u);
  int within = 0;
  for (const auto& p : d.cloud.xyz) within += caster.Distance(tls_from_map.inverse() * p) < 0.006;
  EXPECT_GT(within, int(0.99 * d.cloud.size()));  // σ 1.5 mm: 4σ = 6 mm
}

TEST(Session, RefusesANonEmptyOutAndBadConfigWithExitCode2) {
  const fs::path out = Root() / "busy";
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  EXPECT_EQ(Simulate(With({"--out", out.string()})), 2);
  EXPECT_EQ(formats::ReadFile((out / "keep.txt").string()), "mine");
  const fs::path bad = Root() / "bad";
  EXPECT_EQ(Simulate(With({"--out", bad.string(), "--set", "lidar.no_such_key=1"})), 2);
  EXPECT_EQ(Simulate(With({"--out", bad.string(), "--set", "lidar.mixed_prob=2"})), 2);
  EXPECT_EQ(Simulate({"--preset", "huge", "--out", bad.string()}), 2);
  EXPECT_EQ(Simulate({"--preset", "tiny"}), 2);  // --out is required
  EXPECT_EQ(Simulate({"--preset", "tiny", "--out", bad.string(), "--stations", "/no/such.yaml"}),
            2);
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Session, StationsFromAViewpointListAndAFailedRunLeavesNothing) {
  const fs::path list = Root() / "viewpoints.yaml";
  // The tiny room in the map frame: the run starts at the loop's first side, facing +x.
  std::ofstream(list) << "viewpoints:\n  - {id: A1, x: 0.5, y: 1.5, z: 0, yaw_deg: 90}\n";
  const fs::path out = Root() / "listed";
  ASSERT_EQ(Simulate(With({"--out", out.string(), "--stations", list.string()})), 0);
  EXPECT_TRUE(fs::exists(out / "stations/A1/scans.csv"));
  // truth/stations.yaml holds the viewpoint exactly; station.yaml what the robot believed
  // (off by the configured 5 cm 1σ per axis, 1° in heading).
  const std::vector<formats::StationPoses> truth =
      formats::ReadStations((out / "truth/stations.yaml").string());
  ASSERT_FALSE(truth.empty());
  const Eigen::Isometry3d T = truth[0].map_from_base;
  EXPECT_EQ(truth[0].id, "A1");
  EXPECT_NEAR(T.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(T.translation().y(), 1.5, 1e-12);
  const YAML::Node y = formats::LoadYamlFile((out / "stations/A1/station.yaml").string());
  const Eigen::Isometry3d G =
      formats::YamlRigid(y["map_from_base"], "station.yaml", "map_from_base");
  const double off = (G.translation() - T.translation()).norm();
  EXPECT_GT(off, 1e-6);
  EXPECT_LT(off, 0.3);
  EXPECT_LT(RotationAngle(G, T) * 180 / M_PI, 5.0);
  // A viewpoint outside the building: refused before anything is written.
  std::ofstream(list) << "viewpoints:\n  - {x: 50, y: 50, z: 0, yaw_deg: 0}\n";
  const fs::path fail = Root() / "outside";
  EXPECT_EQ(Simulate(With({"--out", fail.string(), "--stations", list.string()})), 2);
  EXPECT_FALSE(fs::exists(fail));
  for (const auto& e : fs::directory_iterator(Root())) {
    EXPECT_EQ(e.path().filename().string().find("outside.tmp"), std::string::npos);
  }
  // A runtime failure (the output cannot be created): exit 1.
  EXPECT_EQ(Simulate(With({"--out", "/proc/hm_sim_test_no_such/session"})), 1);
  // A malformed list: usage error naming the field.
  std::ofstream(list) << "viewpoints:\n  - {x: 1, y: oops, yaw_deg: 0}\n";
  EXPECT_EQ(Simulate(With({"--out", fail.string(), "--stations", list.string()})), 2);
}

}  // namespace
}  // namespace hm::sim
