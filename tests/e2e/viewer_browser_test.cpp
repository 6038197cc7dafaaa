// The report's 3D view in a real browser (issue 25): on a work dir whose maps are made here
// (a checkered floor, a blue wall, one yellow point in the air at a known place; an export
// "georeferenced" by a known rotation and offset; a TLS 4 mm above the floor), headless
// Chromium with SwiftShader opens W/report/viewer.html from file:// with no console error and
// no request, draws the map in its own colours, and mouse picks give the known points'
// map and CRS coordinates and their distance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/ply.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

const Eigen::Vector3d kLone(2.345, 1.234, 1.5);  // the yellow point in the air
const Eigen::Vector3d kFloor(1.0, 1.0, 0.0);     // a floor grid point

Eigen::Vector3d ToCrs(const Eigen::Vector3d& p) {
  return Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()) * p +
         Eigen::Vector3d(812000.5, 2471000.25, 25.0);
}

// Floor 6 × 4 m every 2 cm (0.5 m checks, red and green), wall at y = 4 (blue), the lone point.
void WriteMaps(const std::string& w) {
  formats::PointCloud map, ex, tls;
  std::vector<std::array<int, 3>> rgb;
  auto add = [&](const Eigen::Vector3d& p, std::array<int, 3> c) {
    map.xyz.push_back(p);
    rgb.push_back(c);
  };
  for (int i = 0; i <= 300; ++i) {
    for (int j = 0; j <= 200; ++j) {
      const double x = 0.02 * i, y = 0.02 * j;
      const bool red = (int(std::floor(x / 0.5)) + int(std::floor(y / 0.5))) % 2 == 0;
      add({x, y, 0}, red ? std::array<int, 3>{200, 30, 30} : std::array<int, 3>{30, 200, 30});
    }
  }
  for (int i = 0; i <= 300; ++i) {
    for (int k = 0; k <= 100; ++k) add({0.02 * i, 4.0, 0.02 * k}, {30, 30, 220});
  }
  add(kLone, {250, 250, 0});
  auto& inten = map.AddField("intensity", formats::ScalarType::kFloat32);
  map.AddField("scan_id", formats::ScalarType::kUInt32);
  for (size_t i = 0; i < map.size(); ++i) inten.values[i] = double(i % 200);
  formats::WritePly(w + "/fine/map.ply", map);
  formats::WritePly(w + "/coarse/map.ply", map);
  ex.position_type = formats::ScalarType::kFloat64;
  for (const auto& p : map.xyz) ex.xyz.push_back(ToCrs(p));
  const char* names[] = {"red", "green", "blue"};
  for (int c = 0; c < 3; ++c) {
    auto& f = ex.AddField(names[c], formats::ScalarType::kUInt8);
    for (size_t i = 0; i < ex.size(); ++i) f.values[i] = rgb[i][size_t(c)];
  }
  ex.AddField("intensity", formats::ScalarType::kFloat32).values = inten.values;
  ex.AddField("colored", formats::ScalarType::kUInt8, 1);
  formats::WritePly(w + "/export/map.ply", ex);
  test::WriteText(w + "/export/deliverables.json", R"({"map_source": "fine",
    "crs": {"frame": "utm", "code": "EPSG:32650"},
    "files": {"map.ply": {"offset": [0, 0, 0]}}})");
  tls.position_type = formats::ScalarType::kFloat64;
  for (size_t i = 0; i + 1 < map.size(); ++i) {
    const Eigen::Vector3d& p = map.xyz[i];
    tls.xyz.push_back(p.z() == 0 ? Eigen::Vector3d(p + Eigen::Vector3d(0.01, 0.01, 0.004)) : p);
  }
  formats::WritePly(w + "/register/tls_in_map.ply", tls);
  test::WriteText(w + "/fine/stations.yaml",
                  "stations:\n  - id: S01\n    map_from_base: {matrix: [1, 0, 0, 3, 0, 1, 0, 2, "
                  "0, 0, 1, 0.3, 0, 0, 0, 1]}\n    states: []\n");
  test::WriteText(w + "/coarse/trajectory.tum",
                  "0 0.5 0.5 0.3 0 0 0 1\n1 5.5 0.5 0.3 0 0 0 1\n2 5.5 3.5 0.3 0 0 0 1\n");
}

TEST(ViewerBrowser, OpensOfflineDrawsTheMapAndPicksKnownPoints) {
  test::TempDir d("viewer-browser");
  test::WriteValidSession(d / "S");
  ASSERT_EQ(test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W")).exit_code,
            0);
  WriteMaps(d / "W");
  auto r = test::RunHybridmap("config metrics --out " + (d / "W/metrics/config.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("report --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(d / "W/report/viewer.html")) << r.output;
  EXPECT_NE(test::ReadText(d / "W/report/index.html").find("href=\"viewer.html\""),
            std::string::npos);
  const std::string support = test::SourceDir() + "/tests/support";
  ASSERT_TRUE(fs::exists(support + "/node_modules/playwright-core"))
      << "npm packages missing: run `make deps` (npm ci in tests/support)";
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "Debian chromium missing: run `make deps`";
  const std::string out_dir = fs::current_path().string() + "/viewer-browser-output";
  fs::create_directories(out_dir);
  auto arg = [](const Eigen::Vector3d& p) {
    return std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z());
  };
  r = test::RunCommand("node '" + support + "/viewer_check.mjs' '" + (d / "W/report/viewer.html") +
                       "' '" + out_dir + "/viewer.png' " + arg(kLone) + " " + arg(kFloor));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_TRUE(j["console_errors"].empty()) << j["console_errors"].dump(2);
  EXPECT_TRUE(j["requests"].empty()) << j["requests"].dump(2);
  ASSERT_TRUE(j["ready"].get<bool>()) << j["error"].dump();
  EXPECT_EQ(j["attributes"], nlohmann::json({"rgb", "intensity", "height", "tls_distance"}));
  EXPECT_NE(j["frame"].get<std::string>().find("EPSG:32650"), std::string::npos) << j["frame"];
  // The TLS lies 4 mm above the floor: the distance ramp ends at about that.
  EXPECT_NE(j["legends"]["tls_distance"].get<std::string>().find("… 4.0 (red)"), std::string::npos)
      << j["legends"].dump(2);

  // Pixels: the map is drawn, in the map's own colours (8-bit exact: sRGB-linear output).
  const auto& px = j["pixels"];
  const double drawn = 1.0 - px["background"].get<double>() / px["total"].get<double>();
  EXPECT_GT(drawn, 0.05) << "the canvas is (nearly) blank";
  const std::vector<std::array<int, 3>> palette = {{200, 30, 30}, {30, 200, 30}, {30, 30, 220},
                                                   {250, 250, 0}, {255, 0, 255}, {255, 96, 0}};
  std::vector<int> count(palette.size(), 0);
  int other = 0;
  for (const auto& s : px["samples"]) {
    bool hit = false;
    for (size_t k = 0; k < palette.size() && !hit; ++k) {
      hit = std::abs(s[0].get<int>() - palette[k][0]) <= 2 &&
            std::abs(s[1].get<int>() - palette[k][1]) <= 2 &&
            std::abs(s[2].get<int>() - palette[k][2]) <= 2;
      if (hit) ++count[k];
    }
    if (!hit) ++other;
  }
  const double n = double(px["samples"].size());
  ASSERT_GT(n, 1000);
  EXPECT_LT(other / n, 0.02) << "colours that are not the map's";
  for (int k = 0; k < 3; ++k) EXPECT_GT(count[size_t(k)] / n, 0.05) << "colour " << k;

  // Picks: map coordinates within the Draco bound (1 mm) and float32, CRS likewise.
  ASSERT_EQ(j["picks"].size(), 2u);
  const Eigen::Vector3d want[2] = {kLone, kFloor};
  for (int i = 0; i < 2; ++i) {
    const auto& p = j["picks"][size_t(i)]["pick"];
    ASSERT_TRUE(p.is_object()) << "nothing picked at " << j["picks"][size_t(i)].dump();
    const Eigen::Vector3d m(p["map"][0], p["map"][1], p["map"][2]);
    const Eigen::Vector3d c(p["crs"][0], p["crs"][1], p["crs"][2]);
    EXPECT_LT((m - want[i]).norm(), 0.0015) << p.dump();
    EXPECT_LT((c - ToCrs(want[i])).norm(), 0.0015) << p.dump();
  }
  const std::string text = j["pick_text"];
  const size_t at = text.find("distance ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NEAR(std::stod(text.substr(at + 9)), (kLone - kFloor).norm(), 0.003) << text;
}

// reports/viewer/vendor/ (what the binary embeds) is what reports/viewer/vendor.sh makes from
// the npm packages pinned in reports/viewer/package-lock.json: three.js bundled by esbuild,
// Draco's decoder as published.
TEST(ViewerVendor, MatchesPinnedNpmPackages) {
  const std::string dir = test::SourceDir() + "/reports/viewer";
  ASSERT_TRUE(fs::exists(dir + "/node_modules/three/package.json"))
      << "npm packages missing: run `make deps` (npm ci in reports/viewer)";
  test::TempDir d("viewer-vendor");
  const auto r = test::RunCommand("sh '" + dir + "/vendor.sh' '" + d.path() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"three.bundle.min.js", "draco_decoder.js", "draco_decoder.wasm", "LICENSE.three"}) {
    ASSERT_TRUE(fs::exists(d / f)) << f;
    EXPECT_TRUE(test::ReadText(d / f) == test::ReadText(dir + "/vendor/" + f))
        << "reports/viewer/vendor/" << f << " differs from what vendor.sh makes: rerun it";
  }
}

}  // namespace
}  // namespace hm
