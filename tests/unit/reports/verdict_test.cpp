// The verdict on the report's first screen: what fails, why, where to look.
#include "reports/verdict.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/test_support.h"

namespace hm::reports {
namespace {

Check C(const std::string& name, const std::string& section, const std::string& value,
        const std::string& verdict) {
  Check c;
  c.name = name;
  c.section = section;
  c.value = value;
  c.threshold = "<= 3.0 mm";
  c.verdict = verdict;
  return c;
}

TEST(Verdict, NamesTheFailingCheckWhyAndWhereToLook) {
  test::TempDir d("verdict");
  test::WriteText(d / "metrics/error_grid_fine.csv",
                  "x_m,y_m,cell_m,n,mean_mm,mean_abs_mm\n1.0,2.0,0.5,10,1.0,2.0\n"
                  "4.5,-3.0,0.5,12,7.5,9.31\n");
  const nlohmann::json m = {{"register", {{"overlap_percent", 87.5}}}, {"metrics", {}}};
  const std::string h =
      VerdictHtml({C("Projection error", "calibration", "", "n/a"),
                   C("Fine accuracy vs TLS", "accuracy", "4.2 mm", "fail")},
                  m, d.path(), {"register", "metrics", "export"},
                  {{"written", true}, {"map", {{"source", "fine"}}}, {"crs", "EPSG:32650"}});
  EXPECT_NE(h.find("FAIL: 1 of 2 checks fail"), std::string::npos) << h;
  EXPECT_NE(h.find("4.2 mm from the TLS"), std::string::npos) << h;
  EXPECT_NE(h.find("x 4.5 m, y -3.0 m (mean |d| 9.3 mm)"), std::string::npos) << h;
  EXPECT_NE(h.find("overlap 87.5 %"), std::string::npos) << h;
  EXPECT_NE(h.find("href=\"#accuracy\""), std::string::npos) << h;
  EXPECT_NE(h.find("distance to TLS"), std::string::npos) << h;
  EXPECT_NE(h.find("Not evaluated"), std::string::npos) << h;
  EXPECT_NE(h.find("Stages not run for this session: export"), std::string::npos) << h;
  EXPECT_NE(h.find("href=\"viewer.html\""), std::string::npos) << h;
}

TEST(Verdict, AFailedStageFailsTheSessionWithItsError) {
  test::TempDir d("verdict-stage");
  test::WriteText(d / "fine/status.json", R"({"error": "fine: station S02 has no scans"})");
  const std::string h = VerdictHtml({C("Colour coverage", "deliverables", "0.950", "pass")},
                                    {{"ingest", {}}}, d.path(), {"ingest", "fine"}, nullptr);
  EXPECT_NE(h.find("FAIL: 0 of 1 checks fail, 1 stage(s) failed"), std::string::npos) << h;
  EXPECT_NE(h.find("Stage fine failed: fine: station S02 has no scans"), std::string::npos) << h;
}

TEST(Verdict, PassWhenEveryCheckPasses) {
  test::TempDir d("verdict-pass");
  const std::string h = VerdictHtml({C("Colour coverage", "deliverables", "0.950", "pass")},
                                    {{"ingest", {}}}, d.path(), {"ingest"}, nullptr);
  EXPECT_NE(h.find("PASS: all 1 checks pass"), std::string::npos) << h;
  EXPECT_EQ(h.find("FAIL"), std::string::npos) << h;
}

}  // namespace
}  // namespace hm::reports
