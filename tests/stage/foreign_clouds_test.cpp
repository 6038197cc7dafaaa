// ingest on clouds written by other tools: a PCL ASCII station scan without per-point time, a
// frame in livox_ros_driver2's layout (reflectivity, timestamp float64 ns), a FAST-LIO frame
// (curvature in ms). Documented in docs/session-format.md, "Clouds from other tools".
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "formats/pcd.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

// A box-room cloud as PCL's pcl::io::savePCDFileASCII writes a PointXYZI cloud.
std::string PclAsciiXyzi(int n) {
  std::ostringstream s;
  s << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n"
    << "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << n << "\nHEIGHT 1\n"
    << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n";
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    s << 2 * std::cos(a) << " " << 2 * std::sin(a) << " " << 0.001 * (i % 500) << " " << (i % 200)
      << "\n";
  }
  return s.str();
}

formats::PointCloud Frame(const std::string& time_field, double scale, double offset) {
  formats::PointCloud c;
  auto& r = c.AddField("reflectivity", formats::ScalarType::kUInt8);
  (void)r;
  for (int i = 0; i < 400; ++i) {
    const double a = 2 * M_PI * i / 400;
    c.xyz.emplace_back(2 * std::cos(a), 2.5 * std::sin(a), 0.5);
  }
  c.Find("reflectivity")->values.assign(400, 40);
  auto& t = c.AddField(time_field, formats::ScalarType::kFloat64);
  for (int i = 0; i < 400; ++i) t.values[i] = offset + scale * 0.1 * i / 400;
  return c;
}

TEST(ForeignClouds, IngestMapsOtherToolsLayoutsAndSaysSo) {
  test::TempDir d("foreign");
  const std::string s = d / "S";
  test::WriteValidSession(s);
  // Station scan: PCL ASCII x y z intensity, no t.
  test::WriteText(s + "/stations/S01/scans/state1.pcd", PclAsciiXyzi(3000));
  // Frame 3 at stamp 100.3: Livox's timestamp (float64 ns, absolute) and reflectivity.
  formats::WritePcd(s + "/lidar/frames/000003.pcd", Frame("timestamp", 1e9, 100.3e9));
  // Frame 4: FAST-LIO's curvature (ms since the frame stamp).
  formats::WritePcd(s + "/lidar/frames/000004.pcd", Frame("curvature", 1e3, 0));
  const auto before = test::SnapshotDir(s);
  auto r = test::RunHybridmap("ingest --session " + s + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reflectivity -> intensity, timestamp [ns, absolute] -> t"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("reflectivity -> intensity, curvature [ms, FAST-LIO] -> t"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(test::SnapshotDir(s), before);  // raw input untouched
  // The index names the mapped copies; their t is seconds since the frame stamp.
  auto index = nlohmann::json::parse(test::ReadText(d / "W/ingest/index.json"));
  const std::string p3 = index["frames"][3]["path"];
  EXPECT_NE(p3.find("/ingest/mapped/lidar/frames/000003.pcd"), std::string::npos) << p3;
  formats::PointCloud m = formats::ReadPcd(p3);
  ASSERT_NE(m.Find("t"), nullptr);
  ASSERT_NE(m.Find("intensity"), nullptr);
  EXPECT_NEAR(m.Find("t")->values[200], 0.05, 1e-6);
  EXPECT_NEAR(index["frames"][3]["t_max"].get<double>(), 0.1 * 399 / 400, 1e-6);
  EXPECT_NEAR(index["frames"][4]["t_max"].get<double>(), 0.1 * 399 / 400, 1e-6);
  // Unmapped clouds keep their raw path.
  EXPECT_EQ(index["frames"][2]["path"].get<std::string>().find("/ingest/mapped/"),
            std::string::npos);
}

TEST(ForeignClouds, AFrameWithoutTimeIsStillRefused) {
  test::TempDir d("foreign-not");
  const std::string s = d / "S";
  test::WriteValidSession(s);
  test::WriteText(s + "/lidar/frames/000005.pcd", PclAsciiXyzi(400));
  auto r = test::RunHybridmap("ingest --session " + s + " --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lidar/frames/000005.pcd: missing field 't'"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace hm
