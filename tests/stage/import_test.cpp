// `hybridmap import` on ROS 1 bags written by Debian's python3-rosbag with genpy-generated
// classes (tests/support/make_bags.py), then `hybridmap ingest` on the result.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "formats/csv.h"
#include "formats/pcd.h"
#include "formats/ros1_msgs.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

class ImportBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("bags");
    auto r = test::RunCommand("/usr/bin/python3 " + test::SourceDir() +
                              "/tests/support/make_bags.py --out " + dir_->path());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    truth_ = nlohmann::json::parse(test::ReadText(Bag("truth.json")));
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string Bag(const std::string& name) { return dir_->path() + "/" + name; }
  static std::string Rig() { return test::SourceDir() + "/tests/data/bag/rig.yaml"; }

  // Imports into out (a fresh folder of `tmp`) and returns the command's result.
  static test::CommandResult Import(const std::string& args, const std::string& out) {
    return test::RunHybridmap("import " + args + " --rig " + Rig() + " --out " + out);
  }
  static test::CommandResult Ingest(const test::TempDir& d, const std::string& session) {
    return test::RunHybridmap("ingest --session " + session + " --work " + (d / "W"));
  }

  static std::unique_ptr<test::TempDir> dir_;
  static nlohmann::json truth_;
};
std::unique_ptr<test::TempDir> ImportBag::dir_;
nlohmann::json ImportBag::truth_;

TEST_F(ImportBag, TheBagsCarryTheMd5sOurDecodersCheck) {
  // genpy's md5 of each definition (what python3-rosbag writes) equals our constants, which
  // the import below checks connection by connection.
  ASSERT_EQ(truth_["md5"].size(), 7u);
  for (const auto& [type, md5] : truth_["md5"].items()) {
    EXPECT_EQ(md5.get<std::string>(), formats::RosKnownMd5(type)) << type;
  }
  EXPECT_EQ(formats::RosKnownMd5("livox_ros_driver2/CustomMsg"),
            "e4d6829bdfe657cb6c21a746c86b21a6");  // the value livox_ros_driver2 publishes
}

TEST_F(ImportBag, CustomMsgRunWithStationPassesIngest) {
  test::TempDir d("imp-custom");
  const std::string out = d / "S";
  auto r = Import("--bag " + Bag("run_custom.bag") + " --station S01=" + Bag("station.bag") +
                      " --set exposure_topic=/camera/exposure",
                  out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Mobile run: every frame, every point (no noise dropped by default), t since the stamp.
  auto frames = formats::ReadCsv(out + "/lidar/frames.csv");
  ASSERT_EQ(frames.rows.size(), 20u);
  const double t0 = truth_["t0"].get<double>();
  double stamp = 0;
  ASSERT_TRUE(formats::ParseDouble(frames.rows[3][1], &stamp));
  EXPECT_NEAR(stamp, t0 + 0.3, 1e-6);
  formats::PointCloud c = formats::ReadPcd(out + "/lidar/frames/" + frames.rows[3][2]);
  ASSERT_EQ(c.size(), 400u);
  const auto* t = c.Find("t");
  ASSERT_NE(t, nullptr);
  EXPECT_NEAR(t->values[200], 0.05, 1e-7);  // offset_time = 100 ms * 200 / 400
  EXPECT_NEAR(c.Find("intensity")->values[5], 25, 0);
  EXPECT_EQ(formats::ReadCsv(out + "/imu.csv").rows.size(), 441u);
  auto images = formats::ReadCsv(out + "/camera/images.csv");
  ASSERT_EQ(images.rows.size(), 2u);
  EXPECT_EQ(images.rows[1][1], "000001.jpg");
  EXPECT_EQ(images.rows[1][2], "4000");  // the latest /camera/exposure before it
  // Station: three stable gimbal states, the encoder angles in degrees, t since the start.
  auto scans = formats::ReadCsv(out + "/stations/S01/scans.csv");
  ASSERT_EQ(scans.rows.size(), 3u);
  const double ts0 = truth_["station_t0"].get<double>();
  for (size_t k = 0; k < 3; ++k) {
    double pitch = 0, yaw = 0, a = 0, b = 0;
    ASSERT_TRUE(formats::ParseDouble(scans.rows[k][1], &pitch));
    ASSERT_TRUE(formats::ParseDouble(scans.rows[k][2], &yaw));
    ASSERT_TRUE(formats::ParseDouble(scans.rows[k][3], &a));
    ASSERT_TRUE(formats::ParseDouble(scans.rows[k][4], &b));
    const auto& s = truth_["station_states"][k];
    EXPECT_NEAR(yaw, s[0].get<double>(), 1e-9) << k;
    EXPECT_NEAR(pitch, s[1].get<double>(), 1e-9) << k;
    EXPECT_NEAR(a, ts0 + s[2].get<double>(), 1e-6) << k;
    EXPECT_NEAR(b, ts0 + s[3].get<double>(), 1e-6) << k;
    formats::PointCloud sc = formats::ReadPcd(out + "/stations/S01/scans/" + scans.rows[k][5]);
    // 500 points per 0.1 s frame, the points whose time lies within the state.
    EXPECT_NEAR(double(sc.size()), 500 * 10 * (b - a), 500) << k;
    double tmax = 0;
    for (double v : sc.Find("t")->values) tmax = std::max(tmax, v);
    EXPECT_LE(tmax, b - a + 1e-6);
    EXPECT_GT(tmax, b - a - 0.01);
  }
  auto simg = formats::ReadCsv(out + "/stations/S01/images.csv");
  ASSERT_EQ(simg.rows.size(), 9u);
  EXPECT_EQ(simg.rows[5][0], "1");
  EXPECT_EQ(simg.rows[5][2], "8000");
  EXPECT_FALSE(fs::exists(out + "/stations/S01/station.yaml"));
  // The session is what ingest accepts.
  auto ing = Ingest(d, out);
  EXPECT_EQ(ing.exit_code, 0) << ing.output;
  const std::string yaml = test::ReadText(out + "/session.yaml");
  // The ids come from the bag's start: its first message, an IMU sample 0.1 s before T0.
  EXPECT_NE(yaml.find("recorded_at: 2026-12-12T07:59:59Z"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("session_id: 2026-12-12_075959"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("site: Test room (bags)"), std::string::npos) << yaml;
  // The JPEGs are the camera's bytes; an independent decoder reads them.
  cv::Mat img = cv::imread(out + "/stations/S01/images/001_02.jpg", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.rows, 48);
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.channels(), 1);
  EXPECT_NEAR(img.at<uint8_t>(0, 0), 140, 1);  // level 40 + 50 * 2 in the top-left block
}

TEST_F(ImportBag, NoiseTagsAreDroppedWhenAsked) {
  test::TempDir d("imp-noise");
  auto r = Import("--bag " + Bag("run_custom.bag") + " --set import.drop_noise=high", d / "S");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  formats::PointCloud c = formats::ReadPcd(d / "S/lidar/frames/000000.pcd");
  EXPECT_EQ(c.size(), 400u - 400u / 20u);  // every 20th point is a tagged ghost
  for (const auto& p : c.xyz) EXPECT_GT(p.norm(), 0.4);
  EXPECT_EQ(Ingest(d, d / "S").exit_code, 0);
}

TEST_F(ImportBag, PointCloud2RunWithRawImagesPassesIngest) {
  test::TempDir d("imp-pc2");
  const std::string out = d / "S";
  auto r = Import("--bag " + Bag("run_pc2.bag") + " --set camera_topic=/camera/image", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("per-point time from timestamp [ns, absolute]"), std::string::npos)
      << r.output;
  formats::PointCloud c = formats::ReadPcd(out + "/lidar/frames/000004.pcd");
  ASSERT_EQ(c.size(), 400u);
  EXPECT_NEAR(c.Find("t")->values[100], 0.025, 1e-6);  // float64 ns: 256 ns resolution
  auto images = formats::ReadCsv(out + "/camera/images.csv");
  ASSERT_EQ(images.rows.size(), 2u);
  EXPECT_EQ(images.rows[0][1], "000000.png");
  EXPECT_EQ(images.rows[0][2], "10000");  // import.exposure_us
  // rgb8 with padded rows → PNG (OpenCV reads BGR): R = level, G = level + row, B = 255 - level.
  cv::Mat img = cv::imread(out + "/camera/000001.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.at<cv::Vec3b>(5, 7), cv::Vec3b(155, 105, 100));
  auto ing = Ingest(d, out);
  EXPECT_EQ(ing.exit_code, 0) << ing.output;
}

TEST_F(ImportBag, StationCloudsWithoutPerPointTimeBecomeScansWithoutT) {
  // x y z intensity only (pcl::PointXYZI as many tools publish): the scans lack t, which
  // ingest accepts for a station (docs/session-format.md); the mobile run keeps its t.
  test::TempDir d("imp-not");
  const std::string out = d / "S";
  auto r =
      Import("--bag " + Bag("run_custom.bag") + " --station S01=" + Bag("station_xyzi.bag"), out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("per-point time from no field"), std::string::npos) << r.output;
  formats::PointCloud sc = formats::ReadPcd(out + "/stations/S01/scans/001.pcd");
  EXPECT_EQ(sc.Find("t"), nullptr);
  EXPECT_NEAR(double(sc.size()), 500 * 16, 500);  // frames stamped within the state
  auto ing = Ingest(d, out);
  EXPECT_EQ(ing.exit_code, 0) << ing.output;
}

struct Broken {
  const char* bag;
  const char* extra;   // more arguments
  const char* expect;  // in the error
};

TEST_F(ImportBag, BrokenBagsFailNamingBagTopicAndMessage) {
  const Broken cases[] = {
      {"broken_not_a_bag.bag", "", "not a readable ROS 1 bag"},
      {"broken_truncated.bag", "", "not a readable ROS 1 bag"},
      {"broken_chunk.bag", "", "corrupt or truncated chunk"},
      {"broken_backwards.bag", "",
       "topic /livox/imu message 58 (sensor_msgs/Imu): stamps go backwards"},
      {"broken_empty_topic.bag", "", "topic /livox/imu (import.imu_topic): empty topic"},
      {"broken_md5.bag", "--set 'camera_topic=\"\"'",
       "topic /livox/lidar: md5 mismatch for livox_ros_driver2/CustomMsg"},
      {"broken_unsupported.bag", "--set 'camera_topic=\"\"'",
       "topic /livox/lidar: unsupported type sensor_msgs/Imu"},
      {"run_custom.bag", "--station S01=@broken_station_moving.bag",
       "topic /gimbal/joint_states: no stable gimbal state"},
      {"run_custom.bag", "--set yaw_joint=pan --station S01=@station.bag",
       "topic /gimbal/joint_states message 0 (sensor_msgs/JointState): needs positions of "
       "joints 'pan' and 'pitch'"},
  };
  for (const Broken& b : cases) {
    test::TempDir d("imp-broken");
    std::string extra = b.extra;
    const size_t at = extra.find('@');
    if (at != std::string::npos) extra.replace(at, 1, dir_->path() + "/");
    auto r = Import("--bag " + Bag(b.bag) + " " + extra, d / "S");
    EXPECT_EQ(r.exit_code, 1) << b.bag << ": " << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << b.bag << ": " << r.output;
    const std::string named = extra.find("station") != std::string::npos ? "station" : b.bag;
    EXPECT_NE(r.output.find(named), std::string::npos) << b.bag << ": " << r.output;
    EXPECT_FALSE(fs::exists(d / "S")) << b.bag;
    EXPECT_TRUE(fs::is_empty(d.path())) << b.bag << ": the hidden work folder was left";
  }
}

TEST_F(ImportBag, RigMissingKeysIsNamed) {
  test::TempDir d("imp-rig");
  std::string rig = test::ReadText(Rig());
  const size_t at = rig.find("  imu:");
  ASSERT_NE(at, std::string::npos);
  test::WriteText(d / "rig.yaml", rig.substr(0, at));
  auto r = test::RunHybridmap("import --bag " + Bag("run_custom.bag") + " --rig " +
                              (d / "rig.yaml") + " --out " + (d / "S"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("rig.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("imu"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "S"));
}

TEST_F(ImportBag, RefusesAnOutFolderWithContentAndBadFlags) {
  test::TempDir d("imp-out");
  test::WriteText(d / "S/keep.txt", "x");
  auto r = Import("--bag " + Bag("run_custom.bag"), d / "S");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not an empty folder"), std::string::npos) << r.output;
  EXPECT_EQ(test::ReadText(d / "S/keep.txt"), "x");
  EXPECT_EQ(Import("--bag " + Bag("run_custom.bag") + " --station S01", d / "T").exit_code, 2);
  EXPECT_EQ(Import("--bag " + Bag("run_custom.bag") + " --set import.nope=1", d / "T").exit_code,
            2);
  auto help = test::RunHybridmap("import --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* s : {"--bag", "--station", "--rig", "gimbal_tolerance_deg", "drop_noise"}) {
    EXPECT_NE(help.output.find(s), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace hm
