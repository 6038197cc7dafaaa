// calibrate on simulated tiny sessions (issue 4's acceptance): three seeds with the initial
// guess off by up to 2° per axis, 5 cm per axis and 5 px in the centre. Rotation is compared in
// the canonical gauge (the affine's image rotation moved into R: the two are the same motion of
// the image and no data tells them apart, see docs/calibrate.md); the raw figure is logged.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

// Simulates and ingests a tiny session (one station, no TLS: calibrate needs neither more).
void MakeSession(const test::TempDir& d, int seed) {
  auto r = test::RunHybridmap(
      "simulate --preset tiny --seed " + std::to_string(seed) + " --out " + (d / "S") +
      " --set perturb.rot_deg=2 --set perturb.trans_m=0.05 --set perturb.centre_px=5"
      " --set station.count=1 --set tls.count=0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

class CalibrateTiny : public ::testing::TestWithParam<int> {
 protected:
  // Simulates, ingests and calibrates; returns the manifest's metrics.
  nlohmann::json Calibrate(const test::TempDir& d) {
    [&] { ASSERT_NO_FATAL_FAILURE(MakeSession(d, GetParam())); }();
    auto r = test::RunHybridmap("calibrate --work " + (d / "W"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    if (r.exit_code != 0) return nullptr;
    const auto j = nlohmann::json::parse(test::ReadText(d / "W/calibrate/manifest.json"));
    std::cout << "seed " << GetParam() << ": " << j["metrics"].dump() << "\n";
    return j["metrics"];
  }
};

// Issue 4's acceptance tolerances (docs/BENCHMARKS.md "Calibrate": 0.035-0.066 deg, 0.9-2.3 mm,
// 0.40-0.48 px, 0.67-0.82 px on these seeds with the defaults).
TEST_P(CalibrateTiny, MeetsTheAcceptanceTolerances) {
  test::TempDir d("calibrate-tiny");
  const nlohmann::json m = Calibrate(d);
  ASSERT_FALSE(m.is_null());
  EXPECT_LE(m["truth_rotation_error_deg"].get<double>(), 0.1);
  EXPECT_LE(m["truth_translation_error_m"].get<double>(), 0.01);
  EXPECT_LE(m["truth_intrinsics_max_px"].get<double>(), 1.0);
  EXPECT_LE(m["projection_error_px"].get<double>(), 1.5);
  EXPECT_GT(m["initial_rotation_error_deg"].get<double>(), 0.5);  // the guess really was off
}

// What the stage does achieve today, so that it cannot get worse unnoticed: the projection
// error meets the 1.5 px, every truth error shrinks to under half of the guess's, and
// every output is written.
TEST_P(CalibrateTiny, ImprovesOnTheGuessAndWritesItsOutputs) {
  test::TempDir d("calibrate-tiny");
  const nlohmann::json m = Calibrate(d);
  ASSERT_FALSE(m.is_null());
  EXPECT_LE(m["projection_error_px"].get<double>(), 1.5);
  EXPECT_LT(m["projection_error_px"].get<double>(),
            0.5 * m["initial_projection_error_px"].get<double>());
  for (const auto& [est, guess] : {std::pair<const char*, const char*>{
                                       "truth_rotation_error_deg", "initial_rotation_error_deg"},
                                   {"truth_translation_error_m", "initial_translation_error_m"},
                                   {"truth_intrinsics_max_px", "initial_intrinsics_max_px"}}) {
    EXPECT_LT(m[est].get<double>(), 0.5 * m[guess].get<double>()) << est;
  }
  for (const char* f : {"calibration.yaml", "fused.png", "camera_edges.png", "lidar_edges.png",
                        "lidar_reflectivity.png", "overlay_before.png", "overlay_after.png",
                        "cost_curves_h32.csv", "cost_curves_h32.svg", "cost_curves_h4.csv",
                        "cost_curves_h4.svg", "cloud_before.ply", "cloud_after.ply"}) {
    EXPECT_TRUE(fs::exists(d / (std::string("W/calibrate/") + f))) << f;
  }
  const std::string cal = test::ReadText(d / "W/calibrate/calibration.yaml");
  EXPECT_NE(cal.find("rounds:"), std::string::npos) << cal;
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrateTiny, ::testing::Values(1, 2, 3));

TEST(Calibrate, TooFewEdgesFailsClearlyAndLeavesNoManifest) {
  test::TempDir d("calibrate-fail");
  ASSERT_NO_FATAL_FAILURE(MakeSession(d, 4));
  auto r = test::RunHybridmap("calibrate --work " + (d / "W") +
                              " --set canny_thresholds=fixed --set canny_low=900"
                              " --set canny_high=1000");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("too few camera edges"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "W/calibrate/manifest.json"));
  r = test::RunHybridmap("calibrate --work " + (d / "W") + " --set min_overlap=1.0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("too little overlap"), std::string::npos) << r.output;
}

TEST(Calibrate, WithoutIngestFailsNamingTheFile) {
  test::TempDir d("calibrate-noingest");
  auto r = test::RunHybridmap("calibrate --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("index.json"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hm
