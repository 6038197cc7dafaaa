// Acceptance on the simulator's tiny preset (issue 5): simulate → ingest → coarse, ATE and RPE
// against the session's truth from the manifest. A failing simulate fails the test.
#include <gtest/gtest.h>

#include "formats/manifest.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

TEST(CoarseOnSimulatedTiny, MeetsTheAccuracyTarget) {
  test::TempDir d("coarse-sim-tiny");
  auto r = test::RunHybridmap("simulate --preset tiny --seed 1 --out " + (d / "S"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("coarse --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const formats::Manifest m = formats::ReadManifest(d / "W/coarse/manifest.json");
  ASSERT_TRUE(m.metrics.contains("truth")) << "the simulated session must carry truth";
  const auto& t = m.metrics["truth"];
  std::cout << "tiny: ATE " << t["ate_rmse_m"] << " m, RPE " << t["rpe_trans_pct"]
            << " %/10 m over " << t["path_length_m"] << " m\n";
  EXPECT_GT(t["path_length_m"].get<double>(), 20.0);
  // Measured 0.9 cm and 0.14 % (seed 1); the demo targets are 5 cm and 1 %.
  EXPECT_LT(t["ate_rmse_m"].get<double>(), 0.025);
  EXPECT_LT(t["rpe_trans_pct"].get<double>(), 0.5);
  EXPECT_EQ(m.metrics["frames_without_update"], 0);
}

}  // namespace
}  // namespace hm
