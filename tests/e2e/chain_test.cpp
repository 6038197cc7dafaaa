// The whole Make chain on a simulated tiny session (issue 10): the figures of every stage
// (calibration, trajectory, station poses, registration, accuracy) against the simulator's
// truth, the report in a real browser, a second run that does nothing, and the nightly batch
// over three tiny sessions, one broken. The session and the chain's work
// dir come from the ctest fixtures E2ESetup.SimulateTiny and E2ESetup.ChainOnTiny
// (tests/e2e/CMakeLists.txt); HM_E2E_DIR names their folder.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "formats/e57.h"
#include "formats/las.h"
#include "formats/ply.h"
#include "formats/stations.h"
#include "formats/yaml_util.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

std::string E2EDir() {
  const char* d = std::getenv("HM_E2E_DIR");
  return d ? d : "";
}
std::string Session() { return E2EDir() + "/tiny7"; }
std::string Work() { return E2EDir() + "/work7"; }

nlohmann::json Metrics(const std::string& stage) {
  const std::string p = Work() + "/" + stage + "/manifest.json";
  if (!fs::exists(p)) return nullptr;
  return nlohmann::json::parse(test::ReadText(p))["metrics"];
}

class Chain : public ::testing::Test {
 protected:
  void SetUp() override {
    if (E2EDir().empty()) GTEST_SKIP() << "HM_E2E_DIR unset: run through ctest (fixtures)";
    ASSERT_TRUE(fs::exists(Work() + "/report/manifest.json"))
        << "the chain fixture did not finish: see E2ESetup.ChainOnTiny's output";
  }
};

TEST_F(Chain, CalibrationAgainstTruth) {
  const auto c = Metrics("calibrate");
  // The paper's projection error (eq. 10) and the report's threshold: at most 3 px.
  EXPECT_LE(c["projection_error_px"].get<double>(), 3.0);
  EXPECT_LT(c["projection_error_px"].get<double>(), c["initial_projection_error_px"].get<double>());
  // Against the simulator's truth (the session's nominal calibration is off by ~2°, ~4 cm,
  // ~7 px): issue 4's bounds, as tests/stage/calibrate_test.cpp asserts on seeds 1-3. This
  // session (seed 7) gave 0.034°, 0.7 mm, 0.55 px, 0.77 px on 2026-12-17.
  EXPECT_LE(c["truth_rotation_error_deg"].get<double>(), 0.1);
  EXPECT_LE(c["truth_translation_error_m"].get<double>(), 0.01);
  EXPECT_LE(c["truth_intrinsics_max_px"].get<double>(), 1.0);
  EXPECT_LE(c["projection_error_px"].get<double>(), 1.5);
  EXPECT_GT(c["initial_rotation_error_deg"].get<double>(), 0.5);  // the guess really was off
}

TEST_F(Chain, CoarseTrajectoryAgainstTruth) {
  const auto t = Metrics("coarse")["truth"];
  EXPECT_LT(t["ate_rmse_m"].get<double>(), 0.025);  // as tests/stage/coarse_sim_test.cpp
  EXPECT_LT(t["rpe_trans_pct"].get<double>(), 0.5);
}

TEST_F(Chain, FineScanAndStationPosesAgainstTruth) {
  const auto e = Metrics("fine")["pose_errors"];
  // Issue 6's figures for every scan pose and for the station positions.
  EXPECT_LE(e["max_scan_rot_deg"].get<double>(), 0.05);
  EXPECT_LE(e["max_scan_trans_mm"].get<double>(), 5.0);
  EXPECT_LE(e["max_station_trans_mm"].get<double>(), 5.0);
  // A station's heading is observable only through its yaw readings (docs/fine.md,
  // "Observability"): its error is about the mean of n encoder errors, σ_enc/√n; 3σ bound.
  const YAML::Node s = formats::LoadYamlFile(Work() + "/ingest/session.yaml");
  const double sigma = s["rig"]["gimbal"]["encoder_sigma_deg"].as<double>();
  std::map<std::string, int> states;
  for (const auto& scan : e["scans"]) ++states[scan["station"].get<std::string>()];
  ASSERT_FALSE(states.empty());
  for (const auto& st : e["stations"]) {
    const int n = states[st["id"].get<std::string>()];
    EXPECT_LE(st["rot_deg"].get<double>(), 3 * sigma / std::sqrt(n)) << st.dump();
  }
}

TEST_F(Chain, RegistrationToTlsAgainstTruth) {
  const auto r = Metrics("register");
  EXPECT_LT(r["truth_translation_error_mm"].get<double>(), 5.0);  // issue 8's figures
  EXPECT_LT(r["truth_rotation_error_deg"].get<double>(), 0.05);
}

TEST_F(Chain, FineMapIsMorePreciseAndMoreAccurateThanTheCoarseMap) {
  const auto m = Metrics("metrics");
  EXPECT_GE(m["fine_precision_planes"].get<int>(), 10);
  EXPECT_EQ(m["fine_precision_planes"], m["coarse_precision_planes"]);  // the same planes
  EXPECT_LT(m["fine_precision_median_mm"].get<double>(),
            m["coarse_precision_median_mm"].get<double>());
  EXPECT_LT(m["fine_accuracy_mean_abs_mm"].get<double>(),
            m["coarse_accuracy_mean_abs_mm"].get<double>());
  EXPECT_LT(m["fine_truth_mesh_mean_mm"].get<double>(),
            m["coarse_truth_mesh_mean_mm"].get<double>());
}

// Issue 21: the simulated TLS reference is E57 (one data3D per setup) and went through
// ingest and register; export's scans.e57 holds one data3D per fine scan, is listed in
// deliverables.json and SHA256SUMS, and converted to LAS equals export's map.laz point for
// point (same order per scan, colour, intensity, time; xyz within one LAS step plus the E57
// quantization).
TEST_F(Chain, TlsReferenceAndScansDeliverableAreE57) {
  const YAML::Node tls = formats::LoadYamlFile(Session() + "/tls/tls.yaml");
  ASSERT_EQ(tls["scans"][0]["format"].as<std::string>(), "e57");
  const formats::E57Data ref = formats::ReadE57Info(Session() + "/tls/reference.e57");
  uint64_t records = 0;
  for (const auto& s : ref.scans) records += s.record_count;
  EXPECT_EQ(Metrics("ingest")["tls"]["points"].get<uint64_t>(), records);

  const std::string out = Work() + "/export";
  const formats::E57Data e57 = formats::ReadE57(out + "/scans.e57");
  const formats::LasData las = formats::ReadLas(out + "/map.laz");
  size_t states = 0;
  for (const auto& st : formats::ReadStations(Work() + "/fine/stations.yaml")) {
    states += st.states.size();
  }
  EXPECT_EQ(e57.scans.size(), states);
  ASSERT_EQ(e57.cloud.size(), las.cloud.size());
  const auto d = nlohmann::json::parse(test::ReadText(out + "/deliverables.json"));
  EXPECT_EQ(d["files"]["scans.e57"]["data3d"].size(), states);
  EXPECT_NE(test::ReadText(out + "/SHA256SUMS").find("  scans.e57\n"), std::string::npos);

  const std::string converted = fs::current_path().string() + "/chain-scans-converted.las";
  const auto r = test::RunHybridmap("convert " + out + "/scans.e57 " + converted);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const formats::LasData c = formats::ReadLas(converted);
  ASSERT_EQ(c.cloud.size(), las.cloud.size());
  // Export's LAS in scan order (point source id = scan id), each scan in map order.
  std::vector<size_t> order;
  const auto& src = las.cloud.Find("point_source_id")->values;
  for (size_t s = 0; s < states; ++s) {
    for (size_t i = 0; i < src.size(); ++i) {
      if (src[i] == double(s)) order.push_back(i);
    }
  }
  ASSERT_EQ(order.size(), las.cloud.size());
  const double step = las.header.scale.x(), e57_bound = 0.5 * std::sqrt(3.0) * 1e-4;
  size_t same = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t i = order[k];
    const double dxyz = (c.cloud.xyz[k] - las.cloud.xyz[i]).cwiseAbs().maxCoeff();
    ASSERT_LE(dxyz, step + e57_bound + 1e-9) << k;
    same += dxyz < 1e-9;
    for (const char* f : {"red", "green", "blue", "intensity"}) {
      ASSERT_EQ(c.cloud.Find(f)->values[k], las.cloud.Find(f)->values[i]) << f << " " << k;
    }
    ASSERT_NEAR(c.cloud.Find("gps_time")->values[k], las.cloud.Find("gps_time")->values[i], 1e-6);
  }
  // Both LAS files use whole-metre offsets and the same step: a coordinate differs only when
  // the 0.1 mm E57 step moved it across a millimetre rounding boundary (~10 % per point).
  EXPECT_GE(double(same), 0.75 * double(order.size()));
}

TEST_F(Chain, ReportOpensInABrowserWithEverySection) {
  const std::string support = test::SourceDir() + "/tests/support";
  ASSERT_TRUE(fs::exists(support + "/node_modules/playwright-core"))
      << "npm packages missing: run `make deps` (npm ci in tests/support)";
  const std::string out_dir = fs::current_path().string() + "/chain-report-output";
  fs::create_directories(out_dir);
  const std::string shot = out_dir + "/report.png";
  auto r = test::RunCommand("node '" + support + "/report_check.mjs' '" + Work() +
                            "/report/index.html' '" + shot +
                            "' summary calibration coarse plan fine precision accuracy "
                            "deliverables run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_TRUE(j["console_errors"].empty()) << j.dump(2);
  EXPECT_TRUE(j["requests"].empty()) << j.dump(2);
  for (auto it = j["sections"].begin(); it != j["sections"].end(); ++it) {
    EXPECT_TRUE(it.value().get<bool>()) << "section " << it.key() << " missing";
  }
  const std::string page = test::ReadText(Work() + "/report/index.html");
  EXPECT_EQ(page.find("could not be drawn"), std::string::npos);
  EXPECT_GT(fs::file_size(shot), 1000u);
}

TEST_F(Chain, SecondRunDoesNothing) {
  auto r = test::RunCommand("make --no-print-directory -f '" + test::SourceDir() +
                            "/pipeline/session.mk' run HM='" + test::HybridmapPath() +
                            "' SESSION='" + Session() + "' WORK='" + Work() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find(" --work "), std::string::npos) << r.output;  // no stage ran
}

// Issue 10's batch test: three tiny sessions, one broken; two complete, one clear failure, a
// summary page and status.json saying so; a second run does nothing.
TEST_F(Chain, NightlyOverThreeTinySessionsOneBroken) {
  test::TempDir d("nightly-tiny");
  const std::string inbox = d / "inbox", out = d / "out";
  for (const char* s : {"site_a", "site_b", "site_c"}) {
    fs::create_directories(inbox);
    fs::copy(Session(), inbox + "/" + s, fs::copy_options::recursive);
  }
  // site_b: a LiDAR frame cut short, found by ingest.
  const std::string frame = inbox + "/site_b/lidar/frames/000010.pcd";
  ASSERT_TRUE(fs::exists(frame));
  fs::resize_file(frame, fs::file_size(frame) / 2);
  const std::string cmd = "make --no-print-directory -C '" + test::SourceDir() +
                          "' nightly -j2 HM='" + test::HybridmapPath() + "' INBOX='" + inbox +
                          "' OUT='" + out + "'";
  auto r = test::RunCommand(cmd);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("session site_b FAILED"), std::string::npos) << r.output;
  for (const char* s : {"site_a", "site_c"}) {
    EXPECT_TRUE(fs::exists(out + "/" + s + "/report/index.html")) << s << "\n" << r.output;
  }
  const auto j = nlohmann::json::parse(test::ReadText(out + "/status.json"));
  ASSERT_EQ(j["sessions"].size(), 3u);
  EXPECT_EQ(j["failed"], 1);
  for (const auto& s : j["sessions"]) {
    if (s["session"] == "site_b") {
      EXPECT_EQ(s["status"], "fail");
      EXPECT_EQ(s["failed_stage"], "ingest");
      EXPECT_NE(s["error"].get<std::string>().find("000010.pcd"), std::string::npos) << s.dump();
    } else {
      // On a failure, the session's own chain log says why (the temp dir is removed).
      const std::string log = out + "/" + s["session"].get<std::string>() + "/.chain.log";
      EXPECT_EQ(s["status"], "pass") << s.dump() << "\n"
                                     << (fs::exists(log) ? test::ReadText(log) : "no " + log);
    }
  }
  ASSERT_TRUE(fs::exists(out + "/index.html"));
  // Each session's row links its report and its 3D view (issue 25).
  EXPECT_NE(test::ReadText(out + "/index.html").find("href=\"site_a/report/viewer.html\""),
            std::string::npos);
  const auto t = fs::last_write_time(out + "/site_a/report/manifest.json");
  r = test::RunCommand(cmd);
  EXPECT_EQ(fs::last_write_time(out + "/site_a/report/manifest.json"), t);
  EXPECT_EQ(test::ReadText(out + "/site_c/.chain.log").find(" --work "), std::string::npos);
}

// Issue 25: the 3D view of the chain's report opens offline in headless Chromium (SwiftShader),
// draws the map in the colours export gave it, and a mouse click on one of its points picks
// that point, which is a point of the fine map (within the view's Draco bound of 1 mm).
TEST_F(Chain, ViewerOpensOfflineAndPicksAPointOfTheFineMap) {
  const std::string html = Work() + "/report/viewer.html";
  ASSERT_TRUE(fs::exists(html));
  const std::string support = test::SourceDir() + "/tests/support";
  const std::string out_dir = fs::current_path().string() + "/chain-viewer-output";
  fs::create_directories(out_dir);
  auto r = test::RunCommand("node '" + support + "/viewer_check.mjs' '" + html + "' '" + out_dir +
                            "/viewer.png' '#3'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_TRUE(j["console_errors"].empty()) << j["console_errors"].dump(2);
  EXPECT_TRUE(j["requests"].empty()) << j["requests"].dump(2);
  ASSERT_TRUE(j["ready"].get<bool>()) << j["error"].dump();
  const auto& px = j["pixels"];
  EXPECT_GT(1.0 - px["background"].get<double>() / px["total"].get<double>(), 0.05);
  // Every drawn colour is one of the exported map's (6 bits per channel), or a station's
  // (magenta) or the trajectory's (orange).
  const formats::PointCloud ex = formats::ReadPly(Work() + "/export/map.ply").cloud;
  std::set<int> colours = {(255 >> 2) << 12 | (255 >> 2), (255 >> 2) << 12 | (96 >> 2) << 6};
  const auto *red = ex.Find("red"), *green = ex.Find("green"), *blue = ex.Find("blue");
  ASSERT_TRUE(red && green && blue);
  for (size_t i = 0; i < ex.size(); ++i) {
    colours.insert(int(red->values[i]) >> 2 << 12 | int(green->values[i]) >> 2 << 6 |
                   int(blue->values[i]) >> 2);
  }
  size_t known = 0;
  for (const auto& s : px["samples"]) {
    known += colours.count(s[0].get<int>() >> 2 << 12 | s[1].get<int>() >> 2 << 6 |
                           s[2].get<int>() >> 2);
  }
  ASSERT_GT(px["samples"].size(), 1000u);
  EXPECT_GT(double(known) / double(px["samples"].size()), 0.98);
  ASSERT_EQ(j["picks"].size(), 1u);
  // The click on one of the view's points picks that point, and it is a fine-map point.
  const auto& p = j["picks"][0]["pick"];
  ASSERT_TRUE(p.is_object()) << "nothing picked: " << j["picks"].dump();
  const Eigen::Vector3d q(p["map"][0], p["map"][1], p["map"][2]);
  const auto& t = j["picks"][0]["point"];
  EXPECT_LT((q - Eigen::Vector3d(t[0], t[1], t[2])).norm(), 1e-4) << j["picks"].dump();
  double best = 1e9;
  for (const auto& m : formats::ReadPly(Work() + "/fine/map.ply").cloud.xyz) {
    best = std::min(best, (m - q).norm());
  }
  EXPECT_LT(best, 0.0015) << p.dump();
}

}  // namespace
}  // namespace hm
