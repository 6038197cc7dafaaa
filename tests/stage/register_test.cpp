// register on a simulated tiny session (as a binary): the map fixture (station scans at their
// true poses, tests/support/map_fixture.h) aligned to the simulated TLS scan, with and
// without tls.yaml's rough initial guess, against truth/tls_from_map.txt.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "stages/common/geometry.h"
#include "stages/register/tls_input.h"
#include "tests/support/map_fixture.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

class RegisterTiny : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("register-tiny");
    auto r = test::RunHybridmap("simulate --preset tiny --seed 11 --out " + (*dir_ / "S"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = test::RunHybridmap("ingest --session " + (*dir_ / "S") + " --work " + (*dir_ / "W"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::filesystem::create_directories(*dir_ / "fixture");
    ASSERT_GT(test::WriteStationMapFixture(*dir_ / "S", *dir_ / "fixture/map.ply", 0.01), 10000u);
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // Runs register into a copy of W with extra --set flags; returns the work dir.
  static std::string Register(const std::string& tag, const std::string& sets) {
    const std::string w = *dir_ / ("W-" + tag);
    std::filesystem::create_directories(w);
    std::filesystem::copy(*dir_ / "W/ingest", w + "/ingest",
                          std::filesystem::copy_options::recursive);
    auto r = test::RunHybridmap("register --work " + w + " --set register.map_path=" +
                                (*dir_ / "fixture/map.ply") + " " + sets);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return w;
  }

  static void ExpectNearTruth(const std::string& w) {
    const Isometry3d truth = reg::ReadMatrixText(*dir_ / "S/truth/tls_from_map.txt");
    const Isometry3d est = reg::ReadMatrixText(w + "/register/tls_from_map.txt");
    // The acceptance: 5 mm and 0.05 deg.
    EXPECT_LT(TranslationDistance(est, truth), 0.005);
    EXPECT_LT(RotationAngle(est, truth) / kDeg, 0.05);
    const auto m = nlohmann::json::parse(test::ReadText(w + "/register/manifest.json"));
    EXPECT_LT(m["metrics"]["truth_translation_error_mm"].get<double>(), 5.0);
    EXPECT_GT(m["metrics"]["overlap_percent"].get<double>(), 50.0);
  }

  static std::unique_ptr<test::TempDir> dir_;
};
std::unique_ptr<test::TempDir> RegisterTiny::dir_;

TEST_F(RegisterTiny, WithTheRoughInitialGuess) {
  const std::string w = Register("guess", "");
  ExpectNearTruth(w);
  const auto j = nlohmann::json::parse(test::ReadText(w + "/register/registration.json"));
  EXPECT_EQ(j["initial"]["method"], "guess");
}

// metrics after register, on the same work dir: vs the registered TLS and vs the true mesh
// the fixture map must measure alike (the TLS is within millimetres of the truth), and both
// maps named in the config are measured on the same planes.
TEST_F(RegisterTiny, MetricsAgainstTheRegisteredTlsAgreeWithTheTrueMesh) {
  const std::string w = Register("metrics", "");
  const std::string map = *dir_ / "fixture/map.ply";
  auto r = test::RunHybridmap("metrics --work " + w + " --set metrics.fine_map_path=" + map +
                              " --set metrics.coarse_map_path=" + map);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto m = nlohmann::json::parse(test::ReadText(w + "/metrics/manifest.json"))["metrics"];
  const auto j = nlohmann::json::parse(test::ReadText(w + "/metrics/metrics.json"));
  EXPECT_GT(m["fine_precision_planes"].get<int>(), 50);
  EXPECT_EQ(m["fine_precision_median_mm"], m["coarse_precision_median_mm"]);  // same map
  const double tls = j["accuracy"]["fine"]["tls"]["point_to_plane_mm"]["mean_abs"];
  const double mesh = j["accuracy"]["fine"]["truth_mesh"]["distance_mm"]["mean"];
  EXPECT_NEAR(tls, mesh, 1.0) << "TLS " << tls << " mm, mesh " << mesh << " mm";
  EXPECT_NEAR(m["fine_accuracy_mean_abs_mm"].get<double>(), tls, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(w + "/metrics/planes.csv"));
}

TEST_F(RegisterTiny, WithoutAGuessByFpfhAndLevelledRansac) {
  const std::string w = Register("global", "--set register.initial_alignment=global");
  ExpectNearTruth(w);
  const auto j = nlohmann::json::parse(test::ReadText(w + "/register/registration.json"));
  EXPECT_EQ(j["initial"]["method"], "global");
  EXPECT_EQ(j["initial"]["global_method"], "levelled");
}

TEST_F(RegisterTiny, WithoutAGuessByPclPrerejectiveRansac) {
  const std::string w = Register("global6",
                                 "--set register.initial_alignment=global "
                                 "--set register.global_method=prerejective");
  ExpectNearTruth(w);
  const auto j = nlohmann::json::parse(test::ReadText(w + "/register/registration.json"));
  EXPECT_EQ(j["initial"]["global_method"], "prerejective");
}

TEST_F(RegisterTiny, NoMapIsAClearError) {
  const std::string w = *dir_ / "W-nomap";
  std::filesystem::create_directories(w);
  std::filesystem::copy(*dir_ / "W/ingest", w + "/ingest",
                        std::filesystem::copy_options::recursive);
  auto r = test::RunHybridmap("register --work " + w);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("coarse/map.ply"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(w + "/register/manifest.json"));
}

}  // namespace
}  // namespace hm
