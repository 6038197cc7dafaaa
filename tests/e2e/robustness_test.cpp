// Faults around the chain on the small valid session of tests/support (issue 20): a read-only
// session folder, two nightly batches on one OUT at once, and session strings that reach the
// HTML report. The whole-chain faults (kills, a full disk, determinism) are in
// crash_safety_test.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "tests/e2e/fault_support.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

std::string MakeRun(const std::string& session, const std::string& work,
                    const std::string& stages) {
  return "make --no-print-directory -f '" + test::SourceDir() + "/pipeline/session.mk' run HM='" +
         test::HybridmapPath() + "' SESSION='" + session + "' WORK='" + work + "' STAGES='" +
         stages + "'";
}

// Raw sessions arrive on read-only media (a recorder's disk, a share): ingest only reads them,
// and the chain runs from the work dir. As root, permission bits do not stop a write, so the
// folder is a read-only bind mount then; otherwise its files and folders lose their write bits.
TEST(ReadOnlySession, IngestsAndRuns) {
  test::TempDir d("ro-session");
  test::WriteValidSession(d / "raw");
  std::string session = d / "raw";
  std::optional<test::Mount> ro;
  if (::geteuid() == 0) {
    ro.emplace(test::Mount::ReadOnlyBind(d / "raw", d / "ro"));
    ASSERT_TRUE(ro->ok()) << ro->why();
    session = d / "ro";
  } else {
    ASSERT_EQ(test::RunCommand("chmod -R a-w '" + session + "'").exit_code, 0);
  }
  EXPECT_FALSE(std::ofstream(session + "/probe").is_open()) << "the session is still writable";
  const auto before = test::SnapshotDir(session);
  auto r = test::RunCommand(MakeRun(session, d / "W", "ingest coarse report"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "W/coarse/manifest.json")) << r.output;
  EXPECT_TRUE(fs::exists(d / "W/report/index.html")) << r.output;
  EXPECT_EQ(test::SnapshotDir(session), before);
  if (::geteuid() != 0) test::RunCommand("chmod -R u+w '" + session + "'");  // for ~TempDir
}

// Two `make nightly` on one OUT: the second refuses at once, naming the first's pid and the
// lock; the first finishes untouched; once it has ended, the lock is free again.
TEST(NightlyLock, SecondBatchOnTheSameOutRefuses) {
  test::TempDir d("nightly-lock");
  const std::string inbox = d / "inbox", out = d / "out";
  for (const char* s : {"site_a", "site_b"}) test::WriteValidSession(inbox + "/" + s);
  const std::string cmd = "make --no-print-directory -C '" + test::SourceDir() +
                          "' nightly -j2 HM='" + test::HybridmapPath() + "' INBOX='" + inbox +
                          "' OUT='" + out + "' STAGES='ingest coarse report'";
  const std::string lock = out + "/.nightly.lock";
  test::Background first(cmd, d / "first.log");
  // The lock file holds the holder's pid once the first batch has it.
  ASSERT_TRUE(test::WaitFor(
      [&] { return !first.Running() || (fs::exists(lock) && fs::file_size(lock) > 0); }, 120))
      << test::ReadText(d / "first.log");
  ASSERT_TRUE(first.Running()) << "the first batch ended before the second could start:\n"
                               << test::ReadText(d / "first.log");
  const std::string holder = test::ReadText(lock).substr(0, test::ReadText(lock).find('\n'));
  auto second = test::RunCommand(cmd);
  const bool first_still_running = first.Running();
  EXPECT_NE(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("in use by another make nightly (pid " + holder), std::string::npos)
      << second.output;
  EXPECT_NE(second.output.find(lock), std::string::npos) << second.output;
  EXPECT_TRUE(first_still_running) << "the refusal must not wait for the first batch";
  ASSERT_EQ(first.Wait(), 0) << test::ReadText(d / "first.log");
  const auto j = nlohmann::json::parse(test::ReadText(out + "/status.json"));
  EXPECT_EQ(j["failed"], 0) << j.dump(2);
  EXPECT_EQ(j["sessions"].size(), 2u);
  // The holder is gone: a new batch takes the lock (and has nothing to redo).
  auto third = test::RunCommand(cmd);
  EXPECT_EQ(third.exit_code, 0) << third.output;
}

// Strings a session controls (site, folder and file names) reach the QA report only escaped.
TEST(ReportEscaping, ScriptInSiteAndFileNamesIsEscaped) {
  test::TempDir d("escape");
  const std::string site = "<script>alert('site')</script>";
  const std::string frame = "<script>alert(0)<x>.pcd";
  const std::string station = "<img src=x onerror=alert(1)>";
  const std::string s = d / "session";
  test::WriteValidSession(s);
  test::ReplaceInFile(s + "/session.yaml", "site: Test room", "site: \"" + site + "\"");
  fs::rename(s + "/lidar/frames/000003.pcd", s + "/lidar/frames/" + frame);
  test::ReplaceInFile(s + "/lidar/frames.csv", "000003.pcd", frame);
  fs::rename(s + "/stations/S01", s + "/stations/" + station);
  test::ReplaceInFile(s + "/stations/" + station + "/station.yaml", "id: S01",
                      "id: \"" + station + "\"");
  test::ReplaceInFile(s + "/session.yaml", "station: S01", "station: \"" + station + "\"");
  const std::string w = d / "W";
  for (const std::string& args : {"ingest --session '" + s + "' --work '" + w + "'",
                                  "coarse --work '" + w + "'", "report --work '" + w + "'"}) {
    auto r = test::RunHybridmap(args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  }
  const std::string page = test::ReadText(w + "/report/index.html");
  for (const std::string& raw :
       {site, frame, station, std::string("<script>"), std::string("onerror=alert")}) {
    EXPECT_EQ(page.find(raw), std::string::npos) << "unescaped in the report: " << raw;
  }
  EXPECT_NE(page.find("&lt;script&gt;alert(&#39;site&#39;)&lt;/script&gt;"), std::string::npos);
  // session_id reaches the page's title and heading; ingest refuses markup there outright.
  test::ReplaceInFile(s + "/session.yaml", "session_id: fixture-1", "session_id: \"<b>x\"");
  auto r = test::RunHybridmap("ingest --session '" + s + "' --work '" + (d / "W2") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("session_id"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hm
