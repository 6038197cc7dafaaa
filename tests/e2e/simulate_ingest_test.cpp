// The simulator and ingest together, as binaries: a tiny simulated session is a valid session.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

TEST(SimulateIngest, TinySessionIngestsCleanly) {
  test::TempDir d("sim-ingest");
  auto r = test::RunHybridmap("simulate --preset tiny --seed 7 --out " + (d / "S"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json m = nlohmann::json::parse(test::ReadText(d / "W/ingest/manifest.json"));
  EXPECT_EQ(m["metrics"]["has_truth"], true);
  EXPECT_GE(m["metrics"]["lidar"]["frames"].get<int>(), 200);  // ≥ 20 m at ≤ 1 m/s, 10 Hz
  EXPECT_NEAR(m["metrics"]["imu"]["rate_hz"].get<double>(), 200, 1);
  EXPECT_NEAR(m["metrics"]["imu"]["median_acc_norm_mps2"].get<double>(), 9.81, 0.3);
  EXPECT_EQ(m["metrics"]["stations"]["count"], 2);
}

}  // namespace
}  // namespace hm
