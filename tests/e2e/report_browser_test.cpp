// The QA report in a real browser: headless Chromium opens it with no console errors and no
// network request, every section is present, and a screenshot is kept in the test's folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

TEST(ReportBrowser, OpensCleanlyWithEverySection) {
  test::TempDir d("report-browser");
  test::WriteValidSession(d / "S");
  ASSERT_EQ(test::RunHybridmap("ingest --session " + (d / "S") + " --work " + (d / "W")).exit_code,
            0);
  auto r = test::RunHybridmap("report --work " + (d / "W"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string support = test::SourceDir() + "/tests/support";
  ASSERT_TRUE(fs::exists(support + "/node_modules/playwright-core"))
      << "npm packages missing: run `make deps` (npm ci in tests/support)";
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "Debian chromium missing: run `make deps`";
  const std::string out_dir = fs::current_path().string() + "/report-browser-output";
  fs::create_directories(out_dir);
  const std::string shot = out_dir + "/report.png";
  r = test::RunCommand(
      "node '" + support + "/report_check.mjs' '" + (d / "W/report/index.html") + "' '" + shot +
      "' summary calibration coarse plan fine precision accuracy deliverables run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_TRUE(j["console_errors"].empty()) << j.dump(2);
  EXPECT_TRUE(j["requests"].empty()) << j.dump(2);
  for (auto it = j["sections"].begin(); it != j["sections"].end(); ++it) {
    EXPECT_TRUE(it.value().get<bool>()) << "section " << it.key() << " missing";
  }
  EXPECT_NE(j["title"].get<std::string>().find("fixture-1"), std::string::npos);
  EXPECT_GT(fs::file_size(shot), 1000u);
}

}  // namespace
}  // namespace hm
