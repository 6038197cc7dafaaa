// calibrate on the inputs of issue 28: monochrome (8-bit grey PNG) brackets on tiny sessions
// must meet issue 4's bounds like colour ones; a calibration capture with a single gimbal state
// covers only part of the ring and says so; a session whose truth/ lacks files runs and skips
// the figures those files give.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

const char* const kGuessOff =
    " --set perturb.rot_deg=2 --set perturb.trans_m=0.05 --set perturb.centre_px=5"
    " --set station.count=1 --set tls.count=0";

void Simulate(const test::TempDir& d, int seed, const std::string& sets) {
  auto r = test::RunHybridmap("simulate --preset tiny --seed " + std::to_string(seed) + " --out " +
                              (d / "S") + kGuessOff + sets);
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

void Ingest(const test::TempDir& d) {
  auto r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

nlohmann::json Metrics(const test::TempDir& d) {
  return nlohmann::json::parse(test::ReadText(d / "W/calibrate/manifest.json"))["metrics"];
}

// The PNG colour type (IHDR byte 25): 0 grey, 2 RGB.
int PngColourType(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char b[26] = {};
  f.read(b, 26);
  return f ? int(static_cast<unsigned char>(b[25])) : -1;
}

class CalibrateMonoTiny : public ::testing::TestWithParam<int> {};

TEST_P(CalibrateMonoTiny, MeetsTheColourBounds) {
  test::TempDir d("calibrate-mono");
  ASSERT_NO_FATAL_FAILURE(Simulate(d, GetParam(), " --set camera.mono=true"));
  const std::string img = d / "S/stations/S01/images/state_00_e1.png";
  ASSERT_EQ(PngColourType(img), 0) << img << " is not an 8-bit grey PNG";
  ASSERT_NO_FATAL_FAILURE(Ingest(d));
  auto r = test::RunHybridmap("calibrate --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json m = Metrics(d);
  std::cout << "mono seed " << GetParam() << ": " << m.dump() << "\n";
  EXPECT_TRUE(m["camera_grey"].get<bool>());
  EXPECT_EQ(PngColourType(d / "W/calibrate/fused.png"), 0);
  EXPECT_LE(m["truth_rotation_error_deg"].get<double>(), 0.1);
  EXPECT_LE(m["truth_translation_error_m"].get<double>(), 0.01);
  EXPECT_LE(m["truth_intrinsics_covered_max_px"].get<double>(), 1.0);
  EXPECT_LE(m["projection_error_px"].get<double>(), 1.5);
  EXPECT_GT(m["initial_rotation_error_deg"].get<double>(), 0.5);  // the guess really was off
  // Five gimbal states see the whole ring: no coverage warning.
  EXPECT_GE(m["ring_coverage_share"].get<double>(), 0.8);
  EXPECT_FALSE(m["ring_coverage_warning"].get<bool>());
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrateMonoTiny, ::testing::Values(1, 2, 3));

// One gimbal state (pitch 0, integrated 5 s: the five states' time): the LiDAR's −7…52° of
// elevation meets the camera's −32…32° ring on its upper part only. The calibration warns, states
// the band, draws it; truth/ without stations.yaml, then without calibration.yaml, is no failure.
TEST(CalibrateMono, OneGimbalStateAndPartialTruth) {
  test::TempDir d("calibrate-onestate");
  ASSERT_NO_FATAL_FAILURE(
      Simulate(d, 5,
               " --set camera.mono=true --set 'station.pitch_deg=[0]' --set 'station.yaw_deg=[0]'"
               " --set station.state_s=5"));
  ASSERT_TRUE(fs::remove(d / "S/truth/stations.yaml"));
  ASSERT_NO_FATAL_FAILURE(Ingest(d));
  auto r = test::RunHybridmap("calibrate --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stations.yaml absent"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("less than min_ring_coverage"), std::string::npos) << r.output;
  nlohmann::json m = Metrics(d);
  std::cout << "one state: " << m.dump() << "\n";
  EXPECT_EQ(m["views"].get<int>(), 1);
  EXPECT_TRUE(m["ring_coverage_warning"].get<bool>());
  const double share = m["ring_coverage_share"].get<double>();
  EXPECT_GT(share, 0.3);
  EXPECT_LT(share, 0.8);
  // The covered band: from about the LiDAR's lowest elevation (−7°, give or take a band of 8°
  // and the guess's tilt) to the top of the ring (32°).
  const double lo = m["ring_coverage_elevation_deg"][0].get<double>();
  const double hi = m["ring_coverage_elevation_deg"][1].get<double>();
  EXPECT_GT(lo, -17.0);
  EXPECT_LT(lo, 1.0);
  EXPECT_GT(hi, 30.0);
  const std::string cal = test::ReadText(d / "W/calibrate/calibration.yaml");
  EXPECT_NE(cal.find("coverage:"), std::string::npos);
  EXPECT_NE(cal.find("elevation_band_deg:"), std::string::npos);
  EXPECT_NE(cal.find("warning:"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "W/calibrate/coverage.png"));
  // truth/calibration.yaml is there: the calibration's errors are; stations.yaml is not: the
  // stitch has no truth error.
  EXPECT_TRUE(m.contains("truth_rotation_error_deg"));
  EXPECT_TRUE(m.contains("truth_intrinsics_covered_max_px"));
  for (const auto& s : m["stitch"]) EXPECT_FALSE(s.contains("truth_error_deg")) << s.dump();

  ASSERT_TRUE(fs::remove(d / "S/truth/calibration.yaml"));
  r = test::RunHybridmap("calibrate --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("calibration.yaml absent"), std::string::npos) << r.output;
  m = Metrics(d);
  EXPECT_FALSE(m.contains("truth_rotation_error_deg"));
  EXPECT_TRUE(m.contains("ring_coverage_share"));
}

}  // namespace
}  // namespace hm
