// The coarse stage through the binary on the fixture session (a static robot in a box room):
// outputs, metrics, external trajectory mode, and the failure cases of the issue.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/csv.h"
#include "formats/manifest.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

// Ingested fixture at d/W (raw session at d/S).
void Ingest(const test::TempDir& d) {
  test::WriteValidSession(d / "S");
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

TEST(CoarseStage, StaticFixtureGivesTheOutputs) {
  test::TempDir d("coarse-ok");
  Ingest(d);
  auto r = test::RunHybridmap("coarse --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"manifest.json", "config.yaml", "log.txt", "trajectory.tum", "map.ply",
                        "frames.csv", "topview.svg"}) {
    EXPECT_TRUE(fs::exists(d / (std::string("W/coarse/") + f))) << f;
  }
  const auto traj = formats::ReadTum(d / "W/coarse/trajectory.tum");
  ASSERT_EQ(traj.size(), 20u);
  for (const auto& p : traj) {
    // The robot stands still: every pose is the map origin (1 cm, 0.2°).
    EXPECT_LT(p.pose.translation().norm(), 0.01) << p.stamp;
    EXPECT_LT(Eigen::AngleAxisd(p.pose.linear()).angle(), 0.0035) << p.stamp;
  }
  EXPECT_NEAR(traj.front().stamp, 100.0 + 0.1 * 399 / 400, 1e-6);  // last point of frame 0
  const formats::PlyData ply = formats::ReadPly(d / "W/coarse/map.ply");
  EXPECT_GT(ply.cloud.size(), 1000u);
  ASSERT_NE(ply.cloud.Find("intensity"), nullptr);
  ASSERT_NE(ply.cloud.Find("frame"), nullptr);
  const formats::CsvTable csv = formats::ReadCsv(d / "W/coarse/frames.csv");
  EXPECT_EQ(csv.rows.size(), 20u);
  EXPECT_GE(csv.Column("rms_residual_m"), 0);
  const formats::Manifest m = formats::ReadManifest(d / "W/coarse/manifest.json");
  EXPECT_EQ(m.status, "ok");
  EXPECT_EQ(m.metrics["frames"], 20);
  EXPECT_EQ(m.metrics["mode"], "lio");
  EXPECT_FALSE(m.metrics.contains("truth"));
  EXPECT_NE(test::ReadText(d / "W/coarse/topview.svg").find("<polyline"), std::string::npos);
}

TEST(CoarseStage, LidarOnlyModeRuns) {
  test::TempDir d("coarse-lo");
  Ingest(d);
  auto r = test::RunHybridmap("coarse --work " + (d / "W") + " --set mode=lidar_only");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto traj = formats::ReadTum(d / "W/coarse/trajectory.tum");
  ASSERT_EQ(traj.size(), 20u);
  EXPECT_LT(traj.back().pose.translation().norm(), 0.01);
}

TEST(CoarseStage, ExternalTrajectoryBuildsTheMap) {
  test::TempDir d("coarse-ext");
  Ingest(d);
  // The robot's own odometry said: 1 m forward, standing still (the fixture is static, so the
  // map is the room shifted by 1 m in x).
  std::vector<formats::StampedPose> ext;
  for (int i = 0; i <= 30; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1, 0, 0);
    ext.push_back({99.5 + 0.1 * i, T});
  }
  formats::WriteTum(d / "ext.tum", ext);
  auto r = test::RunHybridmap("coarse --work " + (d / "W") +
                              " --set mode=external --set external_trajectory=" + (d / "ext.tum"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto traj = formats::ReadTum(d / "W/coarse/trajectory.tum");
  ASSERT_EQ(traj.size(), 20u);
  EXPECT_NEAR(traj[5].pose.translation().x(), 1.0, 1e-9);
  const formats::PlyData ply = formats::ReadPly(d / "W/coarse/map.ply");
  double xmax = -1e9;
  for (const auto& p : ply.cloud.xyz) xmax = std::max(xmax, p.x());
  EXPECT_NEAR(xmax, 3.0, 0.06);  // the wall at x = 2 m, seen from x = 1 m
}

TEST(CoarseStage, ExternalModeWithoutATrajectoryIsAConfigError) {
  test::TempDir d("coarse-ext-bad");
  Ingest(d);
  auto r = test::RunHybridmap("coarse --work " + (d / "W") + " --set mode=external");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("external_trajectory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "W/coarse/manifest.json"));
}

TEST(CoarseStage, TooLittleImuFailsNamingTheFile) {
  test::TempDir d("coarse-imu");
  Ingest(d);
  const formats::CsvTable t = formats::ReadCsv(d / "W/ingest/imu.csv");
  std::vector<std::vector<std::string>> rows(t.rows.begin(), t.rows.begin() + 10);
  formats::WriteCsv(d / "W/ingest/imu.csv", t.header, rows);
  auto r = test::RunHybridmap("coarse --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("imu.csv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("static initialization"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "W/coarse/manifest.json"));
  EXPECT_FALSE(fs::exists(d / "W/coarse/trajectory.tum"));
}

TEST(CoarseStage, FrameWithoutTimeFieldFailsNamingTheFile) {
  test::TempDir d("coarse-not");
  Ingest(d);
  const auto index = formats::ReadSessionIndex(d / "W/ingest/index.json");
  const std::string victim = index.frames[7].path;
  formats::PointCloud c = formats::ReadPcd(victim);
  formats::PointCloud stripped;
  stripped.xyz = c.xyz;
  stripped.fields.push_back(*c.Find("intensity"));
  formats::WritePcd(victim, stripped);
  auto r = test::RunHybridmap("coarse --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(victim), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'t'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "W/coarse/manifest.json"));
}

}  // namespace
}  // namespace hm
