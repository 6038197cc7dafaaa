// `hybridmap import` on ROS 2 bags (rosbag2 sqlite3: metadata.yaml + .db3, CDR bodies) written
// at test time by tests/support/make_ros2_bag.py (Python's sqlite3 and a CDR encoder written
// from the rules, not our C++ code), with the content make_bags.py writes as ROS 1 bags through
// python3-rosbag: both routes must give the same session.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "formats/csv.h"
#include "formats/pcd.h"
#include "formats/yaml_util.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

class ImportRos2 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("ros2bags");
    for (const char* script : {"make_ros2_bag.py", "make_bags.py"}) {
      auto r = test::RunCommand("cd " + test::SourceDir() + "/tests/support && /usr/bin/python3 " +
                                script + " --out " + dir_->path() + " 2>&1");
      ASSERT_EQ(r.exit_code, 0) << script << ": " << r.output;
    }
    truth_ = nlohmann::json::parse(test::ReadText(*dir_ / "ros2_truth.json"));
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string Bag(const std::string& name) { return *dir_ / name; }
  static test::CommandResult Import(const std::string& args, const std::string& out) {
    return test::RunHybridmap("import " + args + " --rig " + test::SourceDir() +
                              "/tests/data/bag/rig.yaml --set exposure_topic=/camera/exposure "
                              "--out " +
                              out);
  }
  static std::unique_ptr<test::TempDir> dir_;
  static nlohmann::json truth_;
};
std::unique_ptr<test::TempDir> ImportRos2::dir_;
nlohmann::json ImportRos2::truth_;

TEST_F(ImportRos2, RunAndStationDecodeAndPassIngest) {
  test::TempDir d("ros2-imp");
  const std::string out = d / "S";
  auto r = Import("--bag " + Bag("run_ros2") + " --station S01=" + Bag("station_ros2") +
                      " --set pose_topic=/robot/pose",
                  out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto frames = formats::ReadCsv(out + "/lidar/frames.csv");
  ASSERT_EQ(frames.rows.size(), 20u);
  EXPECT_EQ(frames.rows[3][1], "1797062400.299999952");  // the script's ns(T0 + 0.3), to the ns
  formats::PointCloud c = formats::ReadPcd(out + "/lidar/frames/" + frames.rows[3][2]);
  const auto& f3 = truth_["frame3"];
  ASSERT_EQ(c.size(), f3["n"].get<size_t>());
  for (int k = 0; k < 3; ++k) EXPECT_EQ(c.xyz[0][k], double(float(f3["xyz0"][k].get<double>())));
  EXPECT_NEAR(c.Find("t")->values[200], f3["offset200"].get<double>() * 1e-9, 1e-9);
  EXPECT_EQ(c.Find("intensity")->values[5], f3["reflectivity5"].get<double>());
  auto imu = formats::ReadCsv(out + "/imu.csv");
  ASSERT_EQ(imu.rows.size(), 441u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(imu.rows[10][size_t(1 + k)],
              formats::FormatDouble(truth_["imu10"]["gyro"][k].get<double>()));
    EXPECT_EQ(imu.rows[10][size_t(4 + k)],
              formats::FormatDouble(truth_["imu10"]["acc"][k].get<double>()));
  }
  auto images = formats::ReadCsv(out + "/camera/images.csv");
  ASSERT_EQ(images.rows.size(), 2u);
  EXPECT_EQ(images.rows[1][2], "4000");  // the exposure topic's latest value
  auto scans = formats::ReadCsv(out + "/stations/S01/scans.csv");
  ASSERT_EQ(scans.rows.size(), 3u);
  EXPECT_EQ(scans.rows[2][1], "45");  // pitch_deg
  EXPECT_EQ(scans.rows[2][2], "90");  // yaw_deg
  EXPECT_EQ(formats::ReadCsv(out + "/stations/S01/images.csv").rows.size(), 9u);
  const auto pose = formats::YamlRigid(
      formats::LoadYamlFile(out + "/stations/S01/station.yaml")["map_from_base"], "", "m");
  EXPECT_NEAR(pose.translation().x(), 1.5, 1e-15);
  EXPECT_NEAR(pose.translation().y(), -2.25, 1e-15);
  EXPECT_NEAR(std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)), 0.5, 1e-12);
  r = test::RunHybridmap("ingest --session " + out + " --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(ImportRos2, GivesTheSessionTheRos1BagsOfTheSameRecordingGive) {
  // make_bags.py's run_custom.bag / station.bag hold the same messages, serialized by
  // python3-rosbag; only the containers and wire formats differ.
  test::TempDir d("ros2-vs-ros1");
  ASSERT_EQ(Import("--bag " + Bag("run_ros2") + " --station S01=" + Bag("station_ros2"), d / "A")
                .exit_code,
            0);
  ASSERT_EQ(
      Import("--bag " + Bag("run_custom.bag") + " --station S01=" + Bag("station.bag"), d / "B")
          .exit_code,
      0);
  for (const auto& e : fs::recursive_directory_iterator(d / "B")) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), d / "B").string();
    EXPECT_EQ(test::ReadText(d / ("A/" + rel)), test::ReadText(e.path().string())) << rel;
  }
}

TEST_F(ImportRos2, RefusesMcapAndTruncatedMessagesNamingWhere) {
  test::TempDir d("ros2-bad");
  fs::copy(Bag("run_ros2"), d / "mcap");
  test::ReplaceInFile(d / "mcap/metadata.yaml", "storage_identifier: sqlite3",
                      "storage_identifier: mcap");
  auto r = Import("--bag " + (d / "mcap"), d / "S1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("metadata.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MCAP is not"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "S1"));
  // The third LiDAR message cut to 40 bytes.
  fs::copy(Bag("run_ros2"), d / "cut");
  r = test::RunCommand("/usr/bin/python3 -c \"import sqlite3; db = sqlite3.connect('" +
                       (d / "cut/run_ros2_0.db3") +
                       "'); db.execute(\\\"UPDATE messages SET data = substr(data, 1, 40) WHERE "
                       "id = (SELECT id FROM messages WHERE topic_id = (SELECT id FROM topics "
                       "WHERE name = '/livox/lidar') ORDER BY timestamp LIMIT 1 OFFSET 2)\\\"); "
                       "db.commit()\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Import("--bag " + (d / "cut"), d / "S2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("topic /livox/lidar message 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("truncated"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "S2"));
}

}  // namespace
}  // namespace hm
