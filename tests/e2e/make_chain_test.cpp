// The Make chain (pipeline/session.mk) on a small session: a second run does nothing; touching
// an input or changing a config key of the stage reruns it; paths with spaces work.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

class MakeChain : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::make_unique<test::TempDir>("make-chain");
    test::WriteValidSession(S());
  }
  std::string S() const { return *dir_ / session_; }
  std::string W() const { return *dir_ / work_; }
  test::CommandResult Make(const std::string& extra = "") {
    return test::RunCommand("make --no-print-directory -f '" + test::SourceDir() +
                            "/pipeline/session.mk' run HM='" + test::HybridmapPath() +
                            "' SESSION='" + S() + "' WORK='" + W() + "' STAGES=ingest " + extra);
  }
  fs::file_time_type ManifestTime() { return fs::last_write_time(W() + "/ingest/manifest.json"); }
  std::unique_ptr<test::TempDir> dir_;
  std::string session_ = "S", work_ = "W";
};

bool Ran(const test::CommandResult& r) {
  return r.output.find("ingest --session") != std::string::npos;
}

TEST_F(MakeChain, RunsOnceThenOnlyOnChange) {
  auto r = Make();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(Ran(r)) << r.output;
  ASSERT_TRUE(fs::exists(W() + "/ingest/manifest.json"));
  auto t1 = ManifestTime();

  r = Make();  // nothing changed: nothing runs
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(Ran(r)) << r.output;
  EXPECT_EQ(ManifestTime(), t1);

  // Touching an input reruns the stage.
  fs::last_write_time(S() + "/imu.csv", fs::file_time_type::clock::now());
  r = Make();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Ran(r)) << r.output;
  r = Make();
  EXPECT_FALSE(Ran(r)) << r.output;

  // Changing a config key of the stage reruns it; the same value again does not.
  r = Make("SET='ingest.max_imu_gap_s=0.06'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Ran(r)) << r.output;
  EXPECT_NE(test::ReadText(W() + "/ingest/config.yaml").find("max_imu_gap_s: 0.06"),
            std::string::npos);
  r = Make("SET='ingest.max_imu_gap_s=0.06'");
  EXPECT_FALSE(Ran(r)) << r.output;
  // A key of another stage's section leaves ingest alone.
  r = Make("SET='ingest.max_imu_gap_s=0.06 report.max_ate_m=0.06'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(Ran(r)) << r.output;
  // A section that does not exist is a config error, loudly.
  r = Make("SET='ingest.max_imu_gap_s=0.06 other.key=1'");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("other"), std::string::npos) << r.output;
}

// SESSION and WORK with spaces: the stage runs once, then again only when a session file (its
// path has spaces too: Make's prerequisites) changes.
TEST_F(MakeChain, PathsWithSpaces) {
  session_ = "raw session/S 1";
  work_ = "work dir/W 1";
  fs::create_directories(S());
  fs::rename(*dir_ / "S", S());
  auto r = Make();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(Ran(r)) << r.output;
  ASSERT_TRUE(fs::exists(W() + "/ingest/manifest.json")) << r.output;
  r = Make();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(Ran(r)) << r.output;
  fs::last_write_time(S() + "/imu.csv", ManifestTime() + std::chrono::seconds(5));
  r = Make();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Ran(r)) << r.output;
}

TEST_F(MakeChain, FailedStageLeavesNothingMakeTakesAsDone) {
  fs::remove(S() + "/lidar/frames/000004.pcd");
  test::WriteText(S() + "/lidar/frames/000004.pcd", "garbage");
  auto r = Make();
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(W() + "/ingest/manifest.json"));
  r = Make();  // and it is retried, not skipped
  EXPECT_TRUE(Ran(r)) << r.output;
}

}  // namespace
}  // namespace hm
