#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/csv.h"
#include "formats/manifest.h"
#include "formats/session_index.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

nlohmann::json WithoutTimes(const std::string& manifest_path) {
  nlohmann::json j = nlohmann::json::parse(test::ReadText(manifest_path));
  for (const char* k : {"started_at", "finished_at", "wall_time_s", "peak_rss_mb"}) j.erase(k);
  return j;
}

TEST(Ingest, ValidSessionWritesTheCanonicalCopy) {
  test::TempDir d("ingest-ok");
  test::WriteValidSession(d / "S");
  auto before = test::SnapshotDir(d / "S");
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::SnapshotDir(d / "S"), before) << "ingest wrote into the raw session";
  for (const char* f : {"manifest.json", "config.yaml", "log.txt", "session.yaml", "imu.csv",
                        "index.json", "summary.json"}) {
    EXPECT_TRUE(fs::exists(d / (std::string("W/ingest/") + f))) << f;
  }
  formats::SessionIndex idx = formats::ReadSessionIndex(d / "W/ingest/index.json");
  EXPECT_EQ(idx.frames.size(), 20u);
  EXPECT_EQ(idx.frames[3].points, 400);
  ASSERT_EQ(idx.stations.size(), 1u);
  EXPECT_EQ(idx.stations[0].scans.size(), 2u);
  EXPECT_EQ(idx.stations[0].images.size(), 6u);
  EXPECT_TRUE(idx.stations[0].has_pose);
  EXPECT_EQ(idx.tls.scan_paths.size(), 1u);
  // IMU converted from g to m/s².
  formats::CsvTable imu = formats::ReadCsv(d / "W/ingest/imu.csv");
  double az;
  ASSERT_TRUE(formats::ParseDouble(imu.rows[0][6], &az));
  EXPECT_NEAR(az, 9.80665, 0.05);
  formats::Manifest m = formats::ReadManifest(d / "W/ingest/manifest.json");
  EXPECT_EQ(m.stage, "ingest");
  EXPECT_EQ(m.status, "ok");
  EXPECT_EQ(m.inputs.size(), 39u);  // every raw file of the fixture is hashed
  EXPECT_EQ(m.config_hash.size(), 64u);
  EXPECT_EQ(m.metrics["lidar"]["frames"], 20);
  EXPECT_NEAR(m.metrics["imu"]["rate_hz"].get<double>(), 200, 1);
  EXPECT_GT(m.peak_rss_mb, 0);
}

TEST(Ingest, TwiceGivesIdenticalManifestsApartFromTimes) {
  test::TempDir d("ingest-twice");
  test::WriteValidSession(d / "S");
  ASSERT_EQ(test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W")).exit_code,
            0);
  nlohmann::json first = WithoutTimes(d / "W/ingest/manifest.json");
  ASSERT_EQ(test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W")).exit_code,
            0);
  EXPECT_EQ(WithoutTimes(d / "W/ingest/manifest.json"), first);
}

TEST(Ingest, ConfigIsResolvedAndRecorded) {
  test::TempDir d("ingest-cfg");
  test::WriteValidSession(d / "S");
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W") +
                              " --set max_imu_gap_s=0.07");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(test::ReadText(d / "W/ingest/config.yaml").find("max_imu_gap_s: 0.07"),
            std::string::npos);
}

TEST(Ingest, BadConfigIsExit2AndNamesTheKey) {
  test::TempDir d("ingest-badcfg");
  test::WriteValidSession(d / "S");
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W") +
                              " --set max_imu_gap_s=-1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("max_imu_gap_s"), std::string::npos) << r.output;
  r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W") +
                         " --set nope=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'nope'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "W/ingest/manifest.json"));
}

TEST(Ingest, RefusesWorkDirInsideTheSession) {
  test::TempDir d("ingest-inside");
  test::WriteValidSession(d / "S");
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "S/work"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("must not be inside"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hm
