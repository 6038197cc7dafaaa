// scans.e57: one data3D per scan, the georeferenced pose (a rotation near the map -> UTM
// Jacobian), and the file read back as the exported points within the E57 step.
#include "stages/export/scans_e57.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "formats/e57.h"
#include "stages/common/geometry.h"

namespace hm::exporter {
namespace {

formats::Georeference Shanghai() {
  formats::Georeference g;
  g.present = true;
  g.lat_deg = 31.2304;
  g.lon_deg = 121.4737;
  g.h_m = 12.0;
  g.heading_deg = 30.0;
  g.crs = "EPSG:32651";
  return g;
}

TEST(ScansE57, GeoreferencedPosesReadBackAsTheExportedPoints) {
  const Georeferencer geo(Shanghai());
  const Eigen::Isometry3d map_from_lidar[2] = {
      MakeIsometry(Eigen::Vector3d(0.1, -0.2, 1.0), Eigen::Vector3d(5, 3, 1.2)),
      MakeIsometry(Eigen::Vector3d(0, 0.3, -2.0), Eigen::Vector3d(-40, 25, 1.5))};
  ExportCloud c;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-8, 8);
  std::vector<Eigen::Vector3d> map_points;
  for (int i = 0; i < 4000; ++i) {
    const uint32_t s = uint32_t(i % 3 == 0);
    const Eigen::Vector3d p = map_from_lidar[s] * Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
    map_points.push_back(p);
    c.scan_id.push_back(s);
    c.intensity.push_back(float(i % 256));
    c.time.push_back(100.0 + 0.01 * i);
    for (int k = 0; k < 3; ++k) c.rgb.push_back(uint8_t((i * (k + 3)) % 256));
    c.colored.push_back(1);
  }
  c.xyz = geo.ApplyAll(map_points);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Isometry3d T = OutputFromScan(geo, map_from_lidar[s]);
    EXPECT_TRUE(T.linear().isUnitary(1e-12));
    EXPECT_GT(T.linear().determinant(), 0);
    // The scanner origin lands on its UTM position; a point 8 m away is off by the UTM scale
    // factor only (0.99986 here, 1.5 deg west of zone 51's meridian: 1.1 mm at 8 m), which the
    // rigid pose cannot hold; the points themselves are stored exactly (below).
    EXPECT_LT((T.translation() - geo.Apply(map_from_lidar[s].translation())).norm(), 1e-9);
    const Eigen::Vector3d q = map_from_lidar[s] * Eigen::Vector3d(8, 0, 0);
    const double err = (T * (map_from_lidar[s].inverse() * q) - geo.Apply(q)).norm();
    EXPECT_GT(err, 0.9e-3);
    EXPECT_LT(err, 1.3e-3);
    c.scans.push_back({"S0" + std::to_string(s + 1) + " state 0", T});
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("hm_scans_e57_" + std::to_string(::getpid()) + ".e57"))
                               .string();
  const nlohmann::json j = WriteScansE57(path, c, CrsInfo{true, "EPSG:32651", "WKT"}, 1e-4, 257);
  const formats::E57Data d = formats::ReadE57(path);
  std::filesystem::remove(path);
  ASSERT_EQ(d.scans.size(), 2u);
  EXPECT_EQ(d.scans[1].name, "S02 state 0");
  EXPECT_EQ(d.coordinate_metadata, "WKT");
  EXPECT_EQ(j["data3d"][1]["points"].get<size_t>(), d.scans[1].point_count);
  // Read back in scan order, each scan in cloud order.
  size_t k = 0;
  for (uint32_t s = 0; s < 2; ++s) {
    for (size_t i = 0; i < c.size(); ++i) {
      if (c.scan_id[i] != s) continue;
      ASSERT_LT(k, d.cloud.size());
      ASSERT_LE((d.cloud.xyz[k] - c.xyz[i]).norm(), 0.5 * std::sqrt(3.0) * 1e-4 + 1e-8) << i;
      ASSERT_EQ(d.cloud.Find("red")->values[k], 257.0 * c.rgb[3 * i]);
      ASSERT_NEAR(d.cloud.Find("intensity")->values[k] * 65535.0, c.intensity[i] * 257.0, 1e-2);
      ASSERT_NEAR(d.cloud.Find("time")->values[k], c.time[i], 1e-9);
      ++k;
    }
  }
  EXPECT_EQ(k, d.cloud.size());
  c.scan_id[7] = 2;  // a point of no scan
  EXPECT_THROW(WriteScansE57(path, c, CrsInfo{}, 1e-4, 257), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace hm::exporter
