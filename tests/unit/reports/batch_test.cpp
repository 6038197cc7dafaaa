// The nightly page links each session's report and, when it was written, its 3D view.
#include "reports/batch.h"

#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace hm::reports {
namespace {

TEST(BatchPage, LinksTheReportAndThe3DView) {
  test::TempDir d("batch-page");
  for (const char* s : {"site_a", "site_b"}) {
    test::WriteText(d / (std::string(s) + "/ingest/manifest.json"), "{}");
    test::WriteText(d / (std::string(s) + "/report/index.html"), "<html></html>");
  }
  test::WriteText(d / "site_a/report/viewer.html", "<html></html>");
  const std::vector<SessionStatus> st = {ReadSessionStatus(d / "site_a", {"ingest"}),
                                         ReadSessionStatus(d / "site_b", {"ingest"})};
  EXPECT_EQ(st[0].viewer_path, "site_a/report/viewer.html");
  EXPECT_EQ(st[1].viewer_path, "");
  const std::string h = BatchPageHtml(st, "nightly");
  EXPECT_NE(h.find("href=\"site_a/report/viewer.html\">3D view</a>"), std::string::npos) << h;
  EXPECT_NE(h.find("href=\"site_b/report/index.html\">report</a>"), std::string::npos) << h;
  EXPECT_EQ(h.find("site_b/report/viewer.html"), std::string::npos) << h;
}

}  // namespace
}  // namespace hm::reports
