// The export stage end to end on a hand-built work dir (TEST FIXTURES, not pipeline
// behaviour): the analytic ring scene of tests/support/ring_scene.h stands in for the
// building; W/calibrate/calibration.yaml, W/coarse/trajectory.tum and W/coarse/map.ply are
// written here as the calibrate and coarse stages would write them (the coarse map's fields
// intensity and frame). Checks: the independent LAS reader (@loaders.gl/las), draco_decoder
// within the bound, the PLY fields, deliverables.json, SHA256SUMS, colour against the truth,
// the local frame, and a missing input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unordered_map>

#include "formats/atomic_file.h"
#include "formats/calibration.h"
#include "formats/draco_io.h"
#include "formats/las.h"
#include "formats/laz.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/stations.h"
#include "formats/tum.h"
#include "stages/export/georef.h"
#include "tests/support/ring_scene.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

namespace fs = std::filesystem;
using test::RingScene;

RingScene Scene() {
  RingScene s;
  s.room = {{-4, -3, 0}, {4, 3, 3}, {0.75, 0.55, 0.35}, true};
  s.solids.push_back({{1.5, 0.8, 0}, {2.5, 1.8, 1.0}, {0.15, 0.6, 0.25}, false});
  s.solids.push_back({{-1.2, -0.1, 0}, {-1.0, 0.1, 3}, {0.8, 0.08, 0.08}, false});
  return s;
}

formats::Georeference Georef() {
  formats::Georeference g;
  g.present = true;
  g.lat_deg = 31.2304;
  g.lon_deg = 121.4737;
  g.h_m = 12.0;
  g.heading_deg = 30.0;
  g.crs = "EPSG:32651";
  return g;
}

void WritePngRgb(const std::string& path, int rows, int cols, const std::vector<uint8_t>& rgb) {
  cv::Mat m(rows, cols, CV_8UC3);
  for (int u = 0; u < rows; ++u) {
    for (int v = 0; v < cols; ++v) {
      const size_t i = (static_cast<size_t>(u) * cols + v) * 3;
      m.at<cv::Vec3b>(u, v) = cv::Vec3b(rgb[i + 2], rgb[i + 1], rgb[i]);
    }
  }
  ASSERT_TRUE(cv::imwrite(path, m)) << path;
}

// map_from_base of the fixture's mobile run: along a line through the room, turning slowly.
Eigen::Isometry3d MapFromBase(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-2.8 + 0.9 * t, -1.5 + 0.5 * t, 1.2);
  T.linear() = Eigen::AngleAxisd(0.2 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

class ExportStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The calibration: camera z up like the simulator's rig (Rz 90°, 10 cm below the LiDAR).
    cal_ = test::SmallRingCalibration(768, 918);
    cal_.camera_from_lidar =
        Eigen::Translation3d(0, 0, -0.10) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
    formats::MakeDirs(dir_ / "W/ingest");
    formats::MakeDirs(dir_ / "W/calibrate");
    formats::MakeDirs(dir_ / "W/coarse");
    formats::MakeDirs(dir_ / "raw/camera");
    formats::WriteCalibration(dir_ / "W/calibrate/calibration.yaml", cal_);

    // Trajectory at 10 Hz for 6 s; the base frame is the LiDAR frame (identity gimbal).
    std::vector<formats::StampedPose> traj;
    for (int i = 0; i <= 60; ++i) traj.push_back({100.0 + 0.1 * i, MapFromBase(0.1 * i)});
    formats::WriteTum(dir_ / "W/coarse/trajectory.tum", traj);
    // The coarse map: every 10th frame scans the room (1° grid), fields intensity and frame.
    formats::PointCloud map;
    std::vector<double> frame, intensity;
    for (int i = 0; i <= 60; i += 10) {
      for (const auto& p : test::ScanScene(scene_, traj[i].pose.translation(), 1.0, -50, 60)) {
        map.xyz.push_back(p);
        frame.push_back(i);
        intensity.push_back(std::fmod(37.0 * map.xyz.size(), 255.0));
      }
    }
    map.AddField("intensity", formats::ScalarType::kFloat32).values = intensity;
    map.AddField("frame", formats::ScalarType::kInt32).values = frame;
    formats::WritePly(dir_ / "W/coarse/map.ply", map);
    points_ = formats::ReadPly(dir_ / "W/coarse/map.ply").cloud.xyz;  // as stored (float32)
    frames_ = frame;

    // Images every 1.5 s, rendered at the camera pose the calibration implies.
    formats::SessionIndex index;
    index.session_root = dir_ / "raw";
    for (double t = 0.25; t < 6.0; t += 1.5) {
      const Eigen::Isometry3d map_from_camera = MapFromBase(t) * cal_.camera_from_lidar.inverse();
      const std::string png = dir_ / ("raw/camera/" + std::to_string(index.images.size()) + ".png");
      WritePngRgb(png, cal_.image.rows, cal_.image.cols,
                  test::RenderRing(scene_, cal_, map_from_camera));
      index.images.push_back({100.0 + t, png, 4000});
      cams_.push_back(map_from_camera.translation());
    }
    formats::WriteSessionIndex(dir_ / "W/ingest/index.json", index);
    WriteSession(true);
  }

  void WriteSession(bool georeferenced) {
    formats::SessionMeta m;
    m.session_id = "export-fixture";
    m.site = "analytic ring scene";
    m.recorded_at = "2026-12-12T08:00:00Z";
    m.lidar.model = "livox-mid360";
    m.camera.model = "ring-omni";
    m.camera.image = cal_.image;
    m.camera.intrinsics = cal_.intrinsics;
    if (georeferenced) m.georeference = Georef();
    formats::WriteSessionYaml(dir_ / "W/ingest/session.yaml", m);
  }

  test::CommandResult Export(const std::string& set = "") {
    return test::RunHybridmap("export --work " + dir_ / "W" + " --set max_time_offset_s=3" + set);
  }

  test::TempDir dir_{"export_stage"};
  RingScene scene_ = Scene();
  formats::Calibration cal_;
  std::vector<Eigen::Vector3d> points_, cams_;
  std::vector<double> frames_;
};

TEST_F(ExportStageTest, WritesDeliverablesThatIndependentReadersAccept) {
  // In the map's order, so that points compare one by one.
  const test::CommandResult r = Export(" --set spatial_order=false");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string out = dir_ / "W/export";
  ASSERT_TRUE(fs::exists(out + "/manifest.json"));
  const exporter::Georeferencer geo(Georef());
  const std::vector<Eigen::Vector3d> utm = geo.ApplyAll(points_);
  const std::string wkt = exporter::CrsWkt("EPSG:32651", false);

  // Our reader: header rules, per-point fields in input order. map.las is off by default.
  EXPECT_FALSE(fs::exists(out + "/map.las"));
  const formats::LasData las = formats::ReadLaz(out + "/map.laz");
  EXPECT_TRUE(las.header.laz);
  ASSERT_EQ(las.header.point_count, points_.size());
  EXPECT_EQ(las.header.point_format, 7);
  EXPECT_EQ(las.header.legacy_point_count, 0u);
  EXPECT_EQ(las.header.wkt_record_count, 1);
  EXPECT_EQ(las.header.wkt, wkt);
  for (int k = 0; k < 3; ++k) {
    const double q = las.header.offset[k] / 0.001;
    EXPECT_NEAR(q, std::round(q), 1e-6);
  }
  const auto* psid = las.cloud.Find("point_source_id");
  const auto* gps = las.cloud.Find("gps_time");
  for (size_t i = 0; i < points_.size(); ++i) {
    ASSERT_LE((las.cloud.xyz[i] - utm[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << i;
    ASSERT_EQ(psid->values[i], frames_[i]);
    ASSERT_NEAR(gps->values[i], 100.0 + 0.1 * frames_[i], 1e-9);
  }

  // The independent reader.
  const std::string support = test::SourceDir() + "/tests/support";
  ASSERT_TRUE(fs::exists(support + "/node_modules/@loaders.gl/las"))
      << "@loaders.gl/las is missing: run `npm ci` in " << support << " (make deps does)";
  const test::CommandResult node =
      test::RunCommand("node " + support + "/las_check.mjs " + out + "/map.laz " +
                       std::to_string(points_.size()) + " 2>" + dir_ / "node.err");
  ASSERT_EQ(node.exit_code, 0) << test::ReadText(dir_ / "node.err");
  const nlohmann::json j = nlohmann::json::parse(node.output);
  EXPECT_EQ(j["version"], "1.4");
  EXPECT_EQ(j["count"].get<size_t>(), points_.size());
  EXPECT_TRUE(j["has_color"].get<bool>());
  EXPECT_EQ(j["crs"]["wkt_records"], 1);
  EXPECT_EQ(j["crs"]["wkt"], wkt);
  for (size_t i = 0; i < points_.size(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(j["first"][i][k].get<double>(), utm[i][k], 0.0005);
  }

  // draco_decoder: every decoded position (+ offset) within the bound of an input point.
  const nlohmann::json d = nlohmann::json::parse(test::ReadText(out + "/deliverables.json"));
  const double bound = d["files"]["map.drc"]["position_error_bound_m"].get<double>();
  EXPECT_LE(bound, 0.001);
  const test::CommandResult dec =
      test::RunCommand("draco_decoder -i " + out + "/map.drc -o " + dir_ / "dec.ply");
  ASSERT_EQ(dec.exit_code, 0) << dec.output;
  const formats::PlyData dply = formats::ReadPly(dir_ / "dec.ply");
  ASSERT_EQ(dply.cloud.size(), points_.size());
  Eigen::Vector3d offset;
  for (int k = 0; k < 3; ++k) offset[k] = d["files"]["map.drc"]["offset"][k].get<double>();
  std::unordered_multimap<long long, size_t> grid;  // input points by 1 cm cell
  auto key = [](const Eigen::Vector3d& p) {
    const Eigen::Vector3d c = (p / 0.01).array().floor();
    return (static_cast<long long>(c.x()) * 73856093) ^ (static_cast<long long>(c.y()) * 19349663) ^
           (static_cast<long long>(c.z()) * 83492791);
  };
  for (size_t i = 0; i < utm.size(); ++i) grid.emplace(key(utm[i]), i);
  double worst = 0;
  for (size_t i = 0; i < dply.cloud.size(); ++i) {
    const Eigen::Vector3d p = dply.cloud.xyz[i] + offset;
    double best = 1e9;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          auto range = grid.equal_range(key(p + 0.01 * Eigen::Vector3d(dx, dy, dz)));
          for (auto it = range.first; it != range.second; ++it) {
            best = std::min(best, (utm[it->second] - p).cwiseAbs().maxCoeff());
          }
        }
      }
    }
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, bound);

  // PLY: binary, double positions, the documented fields.
  const formats::PlyData ply = formats::ReadPly(out + "/map.ply");
  ASSERT_EQ(ply.cloud.size(), points_.size());
  EXPECT_EQ(ply.cloud.position_type, formats::ScalarType::kFloat64);
  for (const char* f : {"red", "green", "blue", "intensity", "scan_id", "colored", "gps_time"}) {
    EXPECT_NE(ply.cloud.Find(f), nullptr) << f;
  }
  EXPECT_LE((ply.cloud.xyz[7] - utm[7]).norm(), 1e-9);

  // Colour: of the coloured points, ≥ 95 % within CIE76 ΔE 10 of the true albedo.
  const auto* col = ply.cloud.Find("colored");
  size_t colored = 0, good = 0;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (col->values[i] == 0) continue;
    ++colored;
    const uint8_t rgb[3] = {static_cast<uint8_t>(ply.cloud.Find("red")->values[i]),
                            static_cast<uint8_t>(ply.cloud.Find("green")->values[i]),
                            static_cast<uint8_t>(ply.cloud.Find("blue")->values[i])};
    const Eigen::Vector3d& p = points_[i];
    const Eigen::Vector3d truth = test::LabFromLinear(scene_.Albedo(scene_.SurfaceOf(p), p));
    good += (test::LabFrom8Bit(rgb, scene_.gamma) - truth).norm() <= 10.0;
  }
  std::printf("coloured %zu of %zu points, %.2f %% of them within dE 10\n", colored, points_.size(),
              100.0 * double(good) / double(colored));
  EXPECT_GT(colored, points_.size() / 2);
  EXPECT_GE(double(good) / double(colored), 0.95);

  // deliverables.json and SHA256SUMS.
  EXPECT_EQ(d["crs"]["code"], "EPSG:32651");
  EXPECT_EQ(d["points"].get<size_t>(), points_.size());
  EXPECT_EQ(d["colored_points"].get<size_t>(), colored);
  EXPECT_NEAR(d["bbox"]["min"][0].get<double>(), las.header.min.x(), 0.001);
  const test::CommandResult sums = test::RunCommand("cd " + out + " && sha256sum -c SHA256SUMS");
  EXPECT_EQ(sums.exit_code, 0) << sums.output;
}

// With write_las, map.las holds the same records, and laz-perf (the reference LASzip decoder)
// decodes every point of map.laz to exactly them; both files are in SHA256SUMS.
TEST_F(ExportStageTest, LazDecodesToTheLasRecordsInLazPerf) {
  const test::CommandResult r = Export(" --set write_las=true");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string out = dir_ / "W/export", err = dir_ / "node.err";
  const test::CommandResult node =
      test::RunCommand("node " + test::SourceDir() + "/tests/support/laz_check.mjs " + out +
                       "/map.laz " + out + "/map.las 2>" + err);
  ASSERT_EQ(node.exit_code, 0) << node.output << test::ReadText(err)
                               << " (npm ci in tests/support?)";
  const nlohmann::json j = nlohmann::json::parse(node.output);
  EXPECT_EQ(j["compared"].get<size_t>(), points_.size());
  EXPECT_TRUE(j["identical"].get<bool>()) << j["first_mismatch"].dump();
  const std::string sums = test::ReadText(out + "/SHA256SUMS");
  EXPECT_NE(sums.find("  map.laz\n"), std::string::npos) << sums;
  EXPECT_NE(sums.find("  map.las\n"), std::string::npos) << sums;
  const nlohmann::json d = nlohmann::json::parse(test::ReadText(out + "/deliverables.json"));
  EXPECT_LT(d["files"]["map.laz"]["bytes"].get<double>(), d["files"]["map.las"]["bytes"]);
}

TEST_F(ExportStageTest, LocalFrameHasNoCrsRecord) {
  WriteSession(false);
  const test::CommandResult r = Export();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const formats::LasHeader h = formats::ReadLasHeader(dir_ / "W/export/map.laz");
  EXPECT_EQ(h.wkt_record_count, 0);
  const nlohmann::json d =
      nlohmann::json::parse(test::ReadText(dir_ / "W/export/deliverables.json"));
  EXPECT_EQ(d["crs"]["frame"], "local map");
  EXPECT_NEAR(h.min.z(), 0.0, 0.002);  // the map frame, not UTM
}

TEST_F(ExportStageTest, MissingCalibrationFailsNamingTheFile) {
  fs::remove(dir_ / "W/calibrate/calibration.yaml");
  const test::CommandResult r = Export();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("calibrate/calibration.yaml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "W/export/manifest.json"));
  EXPECT_FALSE(fs::exists(dir_ / "W/export/map.las"));
  EXPECT_FALSE(fs::exists(dir_ / "W/export/map.laz"));
}

TEST_F(ExportStageTest, BadCoarseMapFrameIsAnError) {
  formats::PointCloud map;
  map.xyz = {{0, 0, 1}};
  map.AddField("frame", formats::ScalarType::kInt32).values = {999};
  formats::WritePly(dir_ / "W/coarse/map.ply", map);
  const test::CommandResult r = Export();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("frame 999"), std::string::npos) << r.output;
}

// W/fine present: the fine map (scan_id = state index in stations.yaml) is exported and the
// station brackets (x0.25, x1, x4, the bright one clipped) colour it.
TEST_F(ExportStageTest, FineMapColouredByStationBrackets) {
  formats::SessionIndex index = formats::ReadSessionIndex(dir_ / "W/ingest/index.json");
  index.images.clear();
  formats::IndexedStation st;
  st.id = "S01";
  formats::StationPoses station;
  station.id = "S01";
  formats::PointCloud fine;
  std::vector<double> sid;
  formats::MakeDirs(dir_ / "raw/S01");
  for (int k = 0; k < 2; ++k) {
    Eigen::Isometry3d map_from_lidar = Eigen::Isometry3d::Identity();
    map_from_lidar.translation() = Eigen::Vector3d(0.5, -1.0, 1.2);
    map_from_lidar.linear() = Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
    st.scans.push_back({k, 0.0, 90.0 * k, 200.0 + k, 201.0 + k, "", 0});
    const Eigen::Isometry3d map_from_camera = map_from_lidar * cal_.camera_from_lidar.inverse();
    for (double gain : {0.25, 1.0, 4.0}) {
      const std::string png =
          dir_ / ("raw/S01/" + std::to_string(k) + "_" + std::to_string(st.images.size()) + ".png");
      WritePngRgb(png, cal_.image.rows, cal_.image.cols,
                  test::RenderRing(scene_, cal_, map_from_camera, gain));
      st.images.push_back({k, png, 4000 * gain});
    }
    station.states.push_back({k, 0.0, 90.0 * k, map_from_lidar, 0});
    for (const auto& p : test::ScanScene(scene_, map_from_lidar.translation(), 1.0, -50, 60)) {
      fine.xyz.push_back(p);
      sid.push_back(k);
    }
  }
  index.stations.push_back(st);
  formats::WriteSessionIndex(dir_ / "W/ingest/index.json", index);
  formats::MakeDirs(dir_ / "W/fine");
  formats::WriteStations(dir_ / "W/fine/stations.yaml", {station});
  fine.AddField("scan_id", formats::ScalarType::kInt32).values = sid;
  formats::WritePly(dir_ / "W/fine/map.ply", fine);
  const std::vector<Eigen::Vector3d> pts = formats::ReadPly(dir_ / "W/fine/map.ply").cloud.xyz;

  for (const char* fusion : {"radiometric", "mertens", "middle"}) {
    const test::CommandResult r =
        // In the map's order, so that points compare one by one with pts.
        test::RunHybridmap("export --work " + dir_ / "W" + " --set spatial_order=false" +
                           " --set bracket_fusion=" + fusion);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json d =
        nlohmann::json::parse(test::ReadText(dir_ / "W/export/deliverables.json"));
    EXPECT_EQ(d["map_source"], "fine");
    EXPECT_EQ(d["colorization"]["views"], 2);
    EXPECT_EQ(d["points"].get<size_t>(), pts.size());
    const formats::PlyData ply = formats::ReadPly(dir_ / "W/export/map.ply");
    size_t colored = 0, good = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      ASSERT_EQ(ply.cloud.Find("scan_id")->values[i], sid[i]);
      if (ply.cloud.Find("colored")->values[i] == 0) continue;
      ++colored;
      const uint8_t rgb[3] = {static_cast<uint8_t>(ply.cloud.Find("red")->values[i]),
                              static_cast<uint8_t>(ply.cloud.Find("green")->values[i]),
                              static_cast<uint8_t>(ply.cloud.Find("blue")->values[i])};
      const Eigen::Vector3d truth =
          test::LabFromLinear(scene_.Albedo(scene_.SurfaceOf(pts[i]), pts[i]));
      good += (test::LabFrom8Bit(rgb, scene_.gamma) - truth).norm() <= 10.0;
    }
    std::printf("bracket_fusion=%s: coloured %zu of %zu, %.2f %% of them within dE 10\n", fusion,
                colored, pts.size(), 100.0 * double(good) / double(colored));
    EXPECT_GT(colored, pts.size() / 2);
    // The middle exposure renders the albedo itself, and so does the radiometric merge at the
    // middle exposure; Mertens fusion is not radiometric (its figure is printed, not tested).
    if (std::string(fusion) != "mertens") {
      EXPECT_GE(double(good) / double(colored), 0.95);
    }
  }
}

}  // namespace
}  // namespace hm
