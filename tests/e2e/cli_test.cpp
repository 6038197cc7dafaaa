// The CLI, run as a binary: help, exit codes, config printing.
#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace hm {
namespace {

TEST(Cli, TopLevelHelpListsTheStages) {
  auto r = test::RunHybridmap("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("ingest"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Validate a raw session folder"), std::string::npos);
  EXPECT_NE(r.output.find("config"), std::string::npos);
}

TEST(Cli, NoArgumentsIsAUsageError) {
  auto r = test::RunHybridmap("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("Usage"), std::string::npos);
}

TEST(Cli, UnknownCommandIsAUsageError) {
  auto r = test::RunHybridmap("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown command 'frobnicate'"), std::string::npos);
}

TEST(Cli, IngestHelpDocumentsEveryOption) {
  auto r = test::RunHybridmap("ingest --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* s :
       {"--session", "--work", "--config", "--set", "max_imu_gap_s", "(double, s)",
        "[default: 0.05]", "min_imu_rate_hz", "acc_unit_tolerance", "max_frame_gap_s",
        "max_point_time_s", "point_time_slack_s", "min_points_per_cloud", "max_problems_per_file",
        "check_images", "Exit codes"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << "help lacks '" << s << "':\n" << r.output;
  }
}

TEST(Cli, IngestWithoutRequiredFlagsIsExit2) {
  EXPECT_EQ(test::RunHybridmap("ingest --work /tmp/x").exit_code, 2);
  EXPECT_EQ(test::RunHybridmap("ingest --session /tmp/x").exit_code, 2);
  EXPECT_EQ(test::RunHybridmap("ingest --session /tmp/x --work /tmp/y --bogus").exit_code, 2);
}

TEST(Cli, MissingSessionFolderIsExit1) {
  test::TempDir d("cli-missing");
  auto r = test::RunHybridmap("ingest --session " + (d / "nope") + " --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
}

TEST(Cli, ConfigPrintsTheResolvedSection) {
  auto r = test::RunHybridmap("config ingest --set max_frame_gap_s=1.5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ingest:"), std::string::npos);
  EXPECT_NE(r.output.find("max_frame_gap_s: 1.5"), std::string::npos) << r.output;
  EXPECT_EQ(test::RunHybridmap("config nosuchstage").exit_code, 2);
  EXPECT_EQ(test::RunHybridmap("config ingest --set max_frame_gap_s=abc").exit_code, 2);
}

TEST(Cli, Version) {
  auto r = test::RunHybridmap("version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("hybridmap "), std::string::npos);
}

}  // namespace
}  // namespace hm
