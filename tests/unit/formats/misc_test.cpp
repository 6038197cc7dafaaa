// TUM, calibration YAML, manifest, SHA-256, atomic writes, image headers.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "formats/atomic_file.h"
#include "formats/calibration.h"
#include "formats/error.h"
#include "formats/image_header.h"
#include "formats/manifest.h"
#include "formats/sha256.h"
#include "formats/tum.h"
#include "tests/support/png_writer.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {
namespace fs = std::filesystem;

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  Sha256 h;  // split updates give the same digest
  h.Update("ab", 2);
  h.Update("c", 1);
  EXPECT_EQ(h.HexDigest(), Sha256Hex("abc"));
}

TEST(Tum, RoundTripAndErrors) {
  test::TempDir d("tum");
  std::vector<StampedPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].stamp = 10 + 0.1 * i;
    poses[i].pose.translation() = Eigen::Vector3d(i, -i, 0.5);
    poses[i].pose.linear() =
        Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  WriteTum(d / "t.tum", poses);
  auto r = ReadTum(d / "t.tum");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r[2].stamp, 10.2, 1e-9);
  EXPECT_TRUE(r[2].pose.isApprox(poses[2].pose, 1e-12));
  EXPECT_THROW(ParseTum("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "dup.tum"), FormatError);
  EXPECT_THROW(ParseTum("1 0 0 0 0 0 0 2\n", "q.tum"), FormatError);
  try {
    ParseTum("# c\n1 0 0 0 0 0 0\n", "short.tum");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

TEST(Calibration, RoundTripAndValidation) {
  test::TempDir d("cal");
  Calibration c;
  c.camera_from_lidar.linear() =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.camera_from_lidar.translation() = Eigen::Vector3d(0.01, -0.02, 0.1);
  c.intrinsics = {1024, 1224, 1.001, 0.0005, -0.0003, {300, 500, -40, 3, -0.5}};
  c.image = {2048, 2448, 250, 1000};
  YAML::Node extra;
  extra["rounds"].push_back(YAML::Node(1));
  WriteCalibration(d / "c.yaml", c, extra);
  Calibration r = ReadCalibration(d / "c.yaml");
  EXPECT_TRUE(r.camera_from_lidar.isApprox(c.camera_from_lidar, 1e-12));
  EXPECT_EQ(r.intrinsics.a, c.intrinsics.a);
  EXPECT_EQ(r.image.cols, 2448);
  test::ReplaceInFile(d / "c.yaml", "rows: 2048", "rows: -1");
  EXPECT_THROW(ReadCalibration(d / "c.yaml"), FormatError);
}

TEST(Calibration, RejectsNonRigidMatrix) {
  YAML::Node n = YAML::Load("camera_from_lidar: {matrix: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}");
  EXPECT_THROW(CalibrationFromYaml(n, "x.yaml"), FormatError);
}

TEST(Manifest, RoundTrip) {
  test::TempDir d("man");
  WriteFileAtomic(d / "in.txt", "hello");
  Manifest m;
  m.stage = "ingest";
  m.inputs = DescribeFiles({d / "in.txt"});
  m.metrics["frames"] = 3;
  WriteManifest(d / "manifest.json", m);
  Manifest r = ReadManifest(d / "manifest.json");
  EXPECT_EQ(r.stage, "ingest");
  ASSERT_EQ(r.inputs.size(), 1u);
  EXPECT_EQ(r.inputs[0].size, 5);
  EXPECT_EQ(r.inputs[0].sha256, Sha256Hex("hello"));
  EXPECT_EQ(r.metrics["frames"], 3);
}

TEST(AtomicFile, NothingUnderFinalNameUntilCommit) {
  test::TempDir d("atomic");
  const std::string path = d / "sub/out.txt";
  {
    AtomicFile f(path);
    f.stream() << "partial";
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::exists(f.temp_path()));
  }  // destroyed without Commit: the temporary is removed, nothing appears
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(d / "sub"));
  {
    AtomicFile f(path);
    f.stream() << "done";
    f.Commit();
  }
  EXPECT_EQ(ReadFile(path), "done");
  WriteFileAtomic(path, "again");  // replaces atomically
  EXPECT_EQ(ReadFile(path), "again");
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "sub"), fs::directory_iterator()), 1);
}

// A run killed mid-write leaves "<name>.tmp-<pid>-<n>"; the next run removes those whose
// process is gone, and leaves alone a live process's (pid 1 is always alive) and other files.
TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemoved) {
  test::TempDir d("stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // now a pid without a process
  const std::string dead = d / ("sub/map.las.tmp-" + std::to_string(child) + "-0");
  const std::string live = d / "map.ply.tmp-1-3";
  const std::string other = d / "notes.tmp-x-1";
  for (const auto& p : {dead, live, other}) test::WriteText(p, "partial");
  EXPECT_EQ(RemoveStaleTemporaries(d.path()), 1);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_EQ(RemoveStaleTemporaries(d / "absent"), 0);
}

TEST(ImageHeader, PngSizeAndErrors) {
  test::TempDir d("img");
  test::WriteGrayPng(d / "a.png", 30, 40, 10);
  ImageInfo i = ReadImageInfo(d / "a.png");
  EXPECT_EQ(i.kind, "png");
  EXPECT_EQ(i.rows, 30);
  EXPECT_EQ(i.cols, 40);
  EXPECT_EQ(i.channels, 1);
  WriteFileAtomic(d / "b.png", "not an image");
  EXPECT_THROW(ReadImageInfo(d / "b.png"), FormatError);
}

}  // namespace
}  // namespace hm::formats
