// A simulated session through ROS 1 bags and back: `simulate --bag` writes the raw recordings
// as bags, `hybridmap import` turns them into a session folder, which must equal the one the
// simulator wrote (apart from file names, the per-point time's ns rounding and a quaternion's
// last bit), and which ingest accepts. Python's rosbag (the ROS reference implementation) reads
// the same bags with the definitions they carry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "formats/csv.h"
#include "formats/pcd.h"
#include "formats/yaml_util.h"
#include "sim/session_bags.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

// The fixture e2e_bags (tests/e2e/setup_bags.sh): S simulated, B its bags, I imported from B.
class BagRoundTrip : public ::testing::Test {
 protected:
  static std::string Dir() {
    const char* d = std::getenv("HM_E2E_DIR");
    return std::string(d ? d : "e2e-data") + "/bags3";
  }
  static std::string S() { return Dir() + "/S"; }
  static std::string B() { return Dir() + "/B"; }
  static std::string I() { return Dir() + "/I"; }
  static test::CommandResult Import(const std::string& bags, const std::string& out) {
    std::string st;
    for (const auto& e : fs::directory_iterator(bags)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("station_", 0) == 0) {
        st += " --station " + f.substr(8, f.size() - 12) + "=" + e.path().string();
      }
    }
    return test::RunHybridmap("import --bag " + bags + "/run.bag" + st + " --rig " + bags +
                              "/rig.yaml --config " + bags + "/import.yaml --out " + out);
  }
};

// Every cell equal, except the file column (import numbers its files).
void ExpectSameCsv(const std::string& a, const std::string& b) {
  const formats::CsvTable x = formats::ReadCsv(a), y = formats::ReadCsv(b);
  ASSERT_EQ(x.header, y.header) << a;
  ASSERT_EQ(x.rows.size(), y.rows.size()) << a;
  const int file = x.Column("file");
  for (size_t i = 0; i < x.rows.size(); ++i) {
    for (size_t k = 0; k < x.header.size(); ++k) {
      if (int(k) != file) {
        EXPECT_EQ(x.rows[i][k], y.rows[i][k]) << a << " row " << i;
      }
    }
  }
}

// The files each CSV lists, pairwise.
std::vector<std::pair<std::string, std::string>> Files(const std::string& a, const std::string& b,
                                                       const std::string& csv,
                                                       const std::string& sub) {
  const formats::CsvTable x = formats::ReadCsv(a + "/" + csv), y = formats::ReadCsv(b + "/" + csv);
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t i = 0; i < x.rows.size() && i < y.rows.size(); ++i) {
    out.emplace_back(a + "/" + sub + x.rows[i][size_t(x.Column("file"))],
                     b + "/" + sub + y.rows[i][size_t(y.Column("file"))]);
  }
  return out;
}

// Same points, intensities and fields; t within `t_tol` [s]. Returns how many t differ.
size_t ExpectSameCloud(const std::string& a, const std::string& b, double t_tol) {
  const formats::PointCloud x = formats::ReadPcd(a), y = formats::ReadPcd(b);
  EXPECT_EQ(x.size(), y.size()) << a;
  EXPECT_EQ(x.fields.size(), y.fields.size()) << a;
  if (x.size() != y.size() || x.fields.size() != y.fields.size()) return 0;
  EXPECT_TRUE(x.xyz == y.xyz) << a;
  EXPECT_EQ(x.Find("intensity")->values, y.Find("intensity")->values) << a;
  size_t differ = 0;
  const auto &tx = x.Find("t")->values, &ty = y.Find("t")->values;
  for (size_t i = 0; i < tx.size(); ++i) {
    if (tx[i] != ty[i]) ++differ;
    EXPECT_LE(std::abs(tx[i] - ty[i]), t_tol) << a << " point " << i;
  }
  return differ;
}

void ExpectSameSession(const std::string& s, const std::string& i, double t_tol) {
  for (const char* f : {"session.yaml", "imu.csv", "lidar/frames.csv"}) {
    EXPECT_EQ(test::ReadText(s + "/" + f), test::ReadText(i + "/" + f)) << f;
  }
  ExpectSameCsv(s + "/camera/images.csv", i + "/camera/images.csv");
  for (const auto& [a, b] : Files(s, i, "camera/images.csv", "camera/")) {
    EXPECT_EQ(test::ReadText(a), test::ReadText(b)) << a;  // PNG bytes as recorded
  }
  size_t frames = 0, differ = 0;
  for (const auto& [a, b] : Files(s, i, "lidar/frames.csv", "lidar/frames/")) {
    differ += ExpectSameCloud(a, b, t_tol);
    ++frames;
  }
  EXPECT_GT(frames, 100u);
  std::cout << frames << " frames; " << differ << " point times differ (ns rounding)\n";
  for (const auto& e : fs::directory_iterator(s + "/stations")) {
    const std::string sid = e.path().filename().string();
    const std::string a = s + "/stations/" + sid, b = i + "/stations/" + sid;
    ExpectSameCsv(a + "/scans.csv", b + "/scans.csv");
    ExpectSameCsv(a + "/images.csv", b + "/images.csv");
    for (const auto& [x, y] : Files(a, b, "scans.csv", "scans/")) ExpectSameCloud(x, y, t_tol);
    for (const auto& [x, y] : Files(a, b, "images.csv", "images/")) {
      EXPECT_EQ(test::ReadText(x), test::ReadText(y)) << x;
    }
    // The pose travels as a quaternion: the matrix comes back to the last bits.
    const auto pa = formats::YamlRigid(formats::LoadYamlFile(a + "/station.yaml")["map_from_base"],
                                       a, "map_from_base");
    const auto pb = formats::YamlRigid(formats::LoadYamlFile(b + "/station.yaml")["map_from_base"],
                                       b, "map_from_base");
    EXPECT_LT((pa.matrix() - pb.matrix()).cwiseAbs().maxCoeff(), 1e-15) << sid;
  }
}

TEST_F(BagRoundTrip, TheImportedSessionEqualsTheSimulatedOne) {
  // CustomMsg offset_time is in ns: a float32 t below 2^-6 s (finer than 1 ns) moves to the ns.
  ExpectSameSession(S(), I(), 1e-9);
}

TEST_F(BagRoundTrip, IngestAcceptsTheImportedSession) {
  test::TempDir w("bag-roundtrip-w");
  auto r = test::RunHybridmap("ingest --session " + I() + " --work " + w.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(BagRoundTrip, PythonRosbagReadsOurBags) {
  auto r =
      test::RunCommand("/usr/bin/python3 " + test::SourceDir() + "/tests/support/check_bags.py " +
                       B() + "/run.bag " + B() + "/station_S01.bag 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;  // every md5 = genpy's of the definition carried
  const auto j = nlohmann::json::parse(r.output);
  const auto& run = j[B() + "/run.bag"]["topics"];
  EXPECT_EQ(run["/livox/lidar"]["type"], "livox_ros_driver2/CustomMsg");
  EXPECT_EQ(run["/livox/lidar"]["count"], formats::ReadCsv(S() + "/lidar/frames.csv").rows.size());
  EXPECT_EQ(run["/livox/imu"]["count"], formats::ReadCsv(S() + "/imu.csv").rows.size());
  EXPECT_EQ(run["/camera/image/compressed"]["count"],
            formats::ReadCsv(S() + "/camera/images.csv").rows.size());
  EXPECT_EQ(run["/camera/exposure"]["count"], run["/camera/image/compressed"]["count"]);
  // The first frame's first point, as python decoded it, is the simulator's.
  const auto frames = formats::ReadCsv(S() + "/lidar/frames.csv");
  const formats::PointCloud c = formats::ReadPcd(S() + "/lidar/frames/" + frames.rows[0][2]);
  const auto& first = run["/livox/lidar"]["first"];
  EXPECT_EQ(first["n"], c.size());
  EXPECT_EQ(first["point_num"], c.size());
  for (int k = 0; k < 3; ++k) EXPECT_EQ(first["xyz"][k].get<double>(), c.xyz[0][k]);
  EXPECT_EQ(first["reflectivity"].get<double>(), c.Find("intensity")->values[0]);
  EXPECT_FALSE(run["/livox/lidar"].contains("stamp_ne_bag_time"));
  const auto& st = j[B() + "/station_S01.bag"]["topics"];
  EXPECT_EQ(st["/gimbal/joint_states"]["first"]["name"], nlohmann::json({"yaw", "pitch"}));
  EXPECT_EQ(st["/robot/pose"]["count"], 1);
  EXPECT_EQ(st["/camera/image/compressed"]["count"],
            formats::ReadCsv(S() + "/stations/S01/images.csv").rows.size());
}

TEST_F(BagRoundTrip, PointCloud2BagsComeBackToTheirTimestampResolution) {
  // livox_ros_driver2's PointCloud2 carries an absolute float64 ns timestamp: 256 ns steps now.
  test::TempDir d("bag-roundtrip-pc2");
  const std::string b2 = d / "B2", i2 = d / "I2";
  sim::WriteBagFolder(S(), b2, "pointcloud2", [](const std::string&) {});
  auto r = Import(b2, i2);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ExpectSameSession(S(), i2, 256e-9);
}

TEST_F(BagRoundTrip, ABagFolderThatExistsIsRefused) {
  test::TempDir d("bag-roundtrip-busy");
  test::WriteText(d / "B/keep.txt", "x");
  auto r = test::RunHybridmap("simulate --preset tiny --out " + (d / "S") + " --bag " + (d / "B"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--bag"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "S"));
}

}  // namespace
}  // namespace hm
