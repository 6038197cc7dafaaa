// The chain under faults (issue 20), on copies of the e2e_chain fixture's work dir (the tiny
// session run once by E2ESetup.ChainOnTiny): fine and export killed with SIGKILL mid-way, a
// disk that fills under export, and the whole chain run a second time. Each time the rerun
// must give deliverables byte-identical to the fixture's uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "tests/e2e/fault_support.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

std::string E2EDir() {
  const char* d = std::getenv("HM_E2E_DIR");
  return d ? d : "";
}
std::string Session() { return E2EDir() + "/tiny7"; }
std::string Work() { return E2EDir() + "/work7"; }

// What may differ between two runs of a stage by design: its log and manifest hold times.
const std::vector<std::string> kTimed = {"log.txt", "manifest.json"};

std::string MakeRun(const std::string& work) {
  return "make --no-print-directory -f '" + test::SourceDir() + "/pipeline/session.mk' run HM='" +
         test::HybridmapPath() + "' SESSION='" + Session() + "' WORK='" + work + "'";
}

// A copy of the fixture's work dir with its timestamps (so Make sees the same state), minus
// the manifest of `stage`: the next `make run` reruns it and everything downstream.
void CopyWorkWithout(const std::string& to, const std::string& stage) {
  ASSERT_EQ(test::RunCommand("cp -a '" + Work() + "' '" + to + "'").exit_code, 0);
  ASSERT_TRUE(fs::remove(to + "/" + stage + "/manifest.json"));
}

size_t Lines(const std::string& path) {
  if (!fs::exists(path)) return 0;
  const std::string t = test::ReadText(path);
  return size_t(std::count(t.begin(), t.end(), '\n'));
}

class CrashSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    if (E2EDir().empty()) GTEST_SKIP() << "HM_E2E_DIR unset: run through ctest (fixtures)";
    ASSERT_TRUE(fs::exists(Work() + "/report/manifest.json"))
        << "the chain fixture did not finish: see E2ESetup.ChainOnTiny's output";
  }

  // Runs the chain on `work` in the background, SIGKILLs the `stage` process once `midway`
  // holds, and checks that Make failed and left no manifest for it.
  void KillMidway(const std::string& work, const std::string& stage,
                  const std::function<bool()>& midway, const std::string& log) {
    test::Background run(MakeRun(work), log);
    pid_t pid = -1;
    ASSERT_TRUE(test::WaitFor(
        [&] {
          const auto p = test::FindDescendants(run.pid(), "hybridmap", stage);
          if (!p.empty()) pid = p.front();
          return pid > 0 || !run.Running();
        },
        900))
        << stage << " did not start in 15 min";
    ASSERT_GT(pid, 0) << stage << " never ran:\n" << test::ReadText(log);
    ASSERT_TRUE(test::WaitFor([&] { return midway() || !run.Running(); }, 900));
    ASSERT_TRUE(run.Running()) << stage << " finished before it could be killed mid-way";
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    EXPECT_NE(run.Wait(), 0) << test::ReadText(log);
    EXPECT_FALSE(fs::exists(work + "/" + stage + "/manifest.json"));
  }

  // The rerun completes, leaves no temporaries, and its deliverables equal the fixture's.
  void RerunMatchesFixture(const std::string& work) {
    const auto r = test::RunCommand(MakeRun(work));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(test::TemporaryFiles(work).empty());
    EXPECT_EQ(test::HashTree(work + "/export", kTimed), test::HashTree(Work() + "/export", kTimed));
  }
};

TEST_F(CrashSafety, FineKilledMidwayThenRerunGivesIdenticalDeliverables) {
  test::TempDir d("kill-fine");
  const std::string w = d / "W";
  CopyWorkWithout(w, "fine");
  // Mid-way: fine has logged more than its start (it is registering scans).
  const size_t start_lines = 2;
  KillMidway(
      w, "fine", [&] { return Lines(w + "/fine/log.txt") > start_lines; }, d / "first.log");
  RerunMatchesFixture(w);
}

TEST_F(CrashSafety, ExportKilledWhileWritingThenRerunGivesIdenticalDeliverables) {
  test::TempDir d("kill-export");
  const std::string w = d / "W";
  CopyWorkWithout(w, "export");
  // While a deliverable is being written (its temporary sibling exists).
  KillMidway(
      w, "export", [&] { return !test::TemporaryFiles(w + "/export").empty(); }, d / "first.log");
  RerunMatchesFixture(w);
}

// A full disk under W: export fails with an error naming its file, Make takes nothing as done,
// no half-written file is left, and once space is freed the next run completes.
TEST_F(CrashSafety, FullDiskUnderExportFailsClearlyThenRecovers) {
  test::TempDir d("disk-full");
  long long used = 0, exported = 0;
  for (const auto& e : fs::recursive_directory_iterator(Work())) {
    if (!e.is_regular_file()) continue;
    used += (long long)e.file_size() + 4096;
    if (e.path().parent_path().filename() == "export") exported += (long long)e.file_size();
  }
  // Room for the copy and, once the filler is gone, for a new set of deliverables beside the
  // old ones (each is written to a temporary before it replaces its predecessor).
  const std::string disk = d / "disk";
  auto mount = test::Mount::Tmpfs(disk, used + exported + (64ll << 20));
  if (!mount.ok()) GTEST_SKIP() << mount.why();
  const std::string w = disk + "/W";
  CopyWorkWithout(w, "export");
  // Leave 256 KiB free: enough for the stage to start and log, not for its deliverables.
  auto r = test::RunCommand("df -B1 --output=avail '" + disk + "' | tail -1");
  const long long avail = std::atoll(r.output.c_str());
  ASSERT_GT(avail, 1 << 20) << r.output;
  ASSERT_EQ(test::RunCommand("fallocate -l " + std::to_string(avail - (256 << 10)) + " '" + disk +
                             "/filler'")
                .exit_code,
            0);
  r = test::RunCommand(MakeRun(w));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(w + "/export/"), std::string::npos) << "no file named:\n" << r.output;
  EXPECT_NE(r.output.find("disk full"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(w + "/export/manifest.json"));
  EXPECT_TRUE(test::TemporaryFiles(w).empty());
  fs::remove(disk + "/filler");
  RerunMatchesFixture(w);
}

// Determinism: the whole chain again from an empty work dir gives deliverables byte-identical
// to the fixture's run (every file of W/export but the log and the manifest, which hold times).
TEST_F(CrashSafety, TinyChainTwiceIsByteIdentical) {
  test::TempDir d("twice");
  const std::string w = d / "W";
  const auto r = test::RunCommand(MakeRun(w));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto second = test::HashTree(w + "/export", kTimed);
  const auto first = test::HashTree(Work() + "/export", kTimed);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(second, first);
}

}  // namespace
}  // namespace hm
