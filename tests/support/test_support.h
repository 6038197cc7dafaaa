// Shared test helpers: temporary folders, running the binary, a tiny valid session fixture,
// and snapshots of a folder (to prove that nothing was written into a raw session).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hm::test {

// A fresh empty folder under the test's temp dir, removed on destruction unless
// HM_KEEP_TEST_DIRS is set in the environment.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& rel) const { return path_ + "/" + rel; }

 private:
  std::string path_;
};

// A gtest fixture with a fresh folder per test, named after the test and removed after it
// (unless HM_KEEP_TEST_DIRS is set): dir_ is the folder, Path("x.las") a file in it.
class TempDirTest : public ::testing::Test {
 protected:
  TempDirTest();
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  TempDir temp_;

 protected:
  const std::filesystem::path dir_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs a shell command line and captures its output.
CommandResult RunCommand(const std::string& command_line);
// Runs build/hybridmap with arguments (shell-quoted by the caller where needed).
CommandResult RunHybridmap(const std::string& args);
// Absolute path of the built binary (from the HM_BINARY compile definition).
std::string HybridmapPath();
// Absolute path of the source tree (HM_SOURCE_DIR).
std::string SourceDir();

// Writes a tiny but complete valid session: a 4×5×3 m box room, 20 LiDAR frames (10 Hz) of
// ~400 points with per-point t, IMU at 200 Hz in g for the frames' span, 2 camera images,
// one station with 2 gimbal states and bracketed images, and a TLS PLY with tls.yaml.
void WriteValidSession(const std::string& dir);

// path (relative) → size:mtime:sha256 of every file under dir, to detect any change.
std::map<std::string, std::string> SnapshotDir(const std::string& dir);

std::string ReadText(const std::string& path);
void WriteText(const std::string& path, const std::string& text);
// Replaces the first occurrence of `from` in a text file; fails the test when absent.
void ReplaceInFile(const std::string& path, const std::string& from, const std::string& to);

}  // namespace hm::test
