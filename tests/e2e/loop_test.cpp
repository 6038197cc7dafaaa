// The paper's coarse-to-fine loop on the tiny preset (issue 7): a mobile run alone → coarse →
// plan; the same run simulated again with stationary scans at the planned viewpoints
// (`simulate --stations W/plan/viewpoints.yaml --mobile-from M`) → coarse → fine. The
// planner's target coverage is lowered so that the loop plans a few stations and stays short.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/stations.h"
#include "formats/yaml_util.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

void Hm(const std::string& args) {
  const auto r = test::RunHybridmap(args);
  ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
}

TEST(Loop, CoarsePlanStationsAtTheViewpointsFine) {
  test::TempDir d("loop");
  ASSERT_NO_FATAL_FAILURE(Hm("simulate --preset tiny --seed 3 --out " + (d / "M") +
                             " --set station.count=0 --set tls.count=0"));
  ASSERT_NO_FATAL_FAILURE(Hm("ingest --session " + (d / "M") + " --work " + (d / "WM")));
  ASSERT_NO_FATAL_FAILURE(Hm("coarse --work " + (d / "WM")));
  ASSERT_NO_FATAL_FAILURE(Hm("plan --work " + (d / "WM") + " --set target_coverage=0.75"));
  const std::string vp = d / "WM/plan/viewpoints.yaml";
  const YAML::Node plan = formats::LoadYamlFile(vp)["viewpoints"];
  ASSERT_GE(plan.size(), 2u);
  ASSERT_LE(plan.size(), 4u) << "the loop is meant to stay short";

  ASSERT_NO_FATAL_FAILURE(Hm("simulate --preset tiny --seed 3 --out " + (d / "S") +
                             " --set tls.count=0 --stations " + vp + " --mobile-from " +
                             (d / "M")));
  // The simulator put its stations where the plan said (truth, map frame).
  const std::vector<formats::StationPoses> truth =
      formats::ReadStations(d / "S/truth/stations.yaml");
  ASSERT_EQ(truth.size(), plan.size());
  for (size_t i = 0; i < plan.size(); ++i) {
    const Eigen::Isometry3d& T = truth[i].map_from_base;
    EXPECT_NEAR(T(0, 3), plan[i]["x"].as<double>(), 1e-6);
    EXPECT_NEAR(T(1, 3), plan[i]["y"].as<double>(), 1e-6);
  }
  ASSERT_NO_FATAL_FAILURE(Hm("ingest --session " + (d / "S") + " --work " + (d / "W")));
  ASSERT_NO_FATAL_FAILURE(Hm("coarse --work " + (d / "W")));
  ASSERT_NO_FATAL_FAILURE(Hm("fine --work " + (d / "W")));
  const auto m = nlohmann::json::parse(test::ReadText(d / "W/fine/manifest.json"))["metrics"];
  EXPECT_EQ(m["stations"].get<size_t>(), plan.size());
  EXPECT_TRUE(m["converged"].get<bool>());
  const auto& e = m["pose_errors"];
  // This test is about the loop's interfaces; fine's absolute accuracy is asserted on the
  // chain's session (tests/e2e/chain_test.cpp, issue 6's figures). Here the stations stand
  // where the plan put them, often at the edge of the mobile run's coverage, and fine anchors to
  // the coarse map there, so only a large improvement on the gimbal-only start is required.
  EXPECT_LT(e["max_scan_rot_deg"].get<double>(), 0.25 * e["max_initial_scan_rot_deg"].get<double>())
      << e.dump();
  EXPECT_LT(e["max_scan_trans_mm"].get<double>(),
            0.25 * e["max_initial_scan_trans_mm"].get<double>())
      << e.dump();
}

}  // namespace
}  // namespace hm
