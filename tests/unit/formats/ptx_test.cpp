// PTX reader and writer: the matrix convention on a hand-written file, a multi-scan round trip
// with missing returns and colour, and malformed files rejected with their line.
#include "formats/ptx.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

class PtxTest : public test::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) const {
    WriteFileAtomic(Path(name), text);
    return Path(name);
  }
};

// One 2 x 2 scan whose matrix turns +90 degrees about z (x onto y) and shifts by (10, 20, 30):
// stored for row vectors, so the rotation's columns appear as rows and the shift last.
const char kRotated[] =
    "2\n2\n"
    "10 20 30\n0 1 0\n-1 0 0\n0 0 1\n"
    "0 1 0 0\n-1 0 0 0\n0 0 1 0\n10 20 30 1\n"
    "1 2 3 0.5\n"
    "0 0 0 0\n"
    "-4 0.5 1 0.25\n"
    "0 0 0 0.5\r\n";

TEST_F(PtxTest, HeaderMatrixIsAppliedAsRowVectorTransform) {
  PtxData d = ReadPtx(Write("rot.ptx", kRotated));
  ASSERT_EQ(d.scans.size(), 1u);
  ASSERT_EQ(d.cloud.size(), 2u);
  EXPECT_EQ(d.scans[0].missing, 2u);
  EXPECT_FALSE(d.scans[0].has_rgb);
  // (1, 2, 3) -> (10 - 2, 20 + 1, 30 + 3).
  EXPECT_NEAR((d.cloud.xyz[0] - Eigen::Vector3d(8, 21, 33)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((d.cloud.xyz[1] - Eigen::Vector3d(9.5, 16, 31)).norm(), 0.0, 1e-12);
  EXPECT_EQ(d.cloud.Find("intensity")->values[1], 0.25);
  const Eigen::Matrix4d& m = d.scans[0].header.common_from_scan;
  EXPECT_NEAR(
      (m.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
      1e-12);
  EXPECT_EQ(d.cloud.Find("red"), nullptr);
}

PtxScanGrid MakeGrid(int cols, int rows, const Eigen::Isometry3d& common_from_scan, bool rgb,
                     unsigned salt) {
  PtxScanGrid g;
  g.header.columns = cols;
  g.header.rows = rows;
  g.header.common_from_scan = common_from_scan.matrix();
  g.header.scanner_position = common_from_scan.translation();
  g.header.scanner_axes = common_from_scan.rotation().transpose();
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) {
      const double az = 2.0 * M_PI * c / cols, el = -0.8 + 1.6 * r / rows;
      const double range = 3.0 + 0.37 * ((c * 7 + r * 3 + salt) % 11);
      bool miss = (c + r + salt) % 9 == 0;  // sky, glass: no return
      g.xyz.push_back(miss ? Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())
                           : Eigen::Vector3d(range * std::cos(el) * std::cos(az),
                                             range * std::cos(el) * std::sin(az),
                                             range * std::sin(el)));
      g.intensity.push_back(static_cast<float>(((c + 2 * r) % 100) / 100.0));
      if (rgb) {
        g.rgb.push_back({static_cast<uint8_t>(c % 256), static_cast<uint8_t>(r % 256),
                         static_cast<uint8_t>((c + r) % 256)});
      }
    }
  }
  return g;
}

TEST_F(PtxTest, MultiScanRoundTrip) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  a.translate(Eigen::Vector3d(102.5, -40.25, 1.5));
  a.rotate(Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.translate(Eigen::Vector3d(-7.0, 3.0, 0.2));
  b.rotate(Eigen::AngleAxisd(-2.1, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()));
  std::vector<PtxScanGrid> scans = {MakeGrid(60, 40, a, true, 1), MakeGrid(30, 20, b, false, 4)};
  WritePtx(Path("two.ptx"), scans);
  PtxData d = ReadPtx(Path("two.ptx"));
  ASSERT_EQ(d.scans.size(), 2u);
  size_t i = 0;
  for (size_t s = 0; s < scans.size(); ++s) {
    const PtxScanGrid& g = scans[s];
    const PtxScanInfo& info = d.scans[s];
    EXPECT_EQ(info.first_point, i);
    EXPECT_EQ(info.has_rgb, !g.rgb.empty());
    EXPECT_EQ(info.header.columns, g.header.columns);
    EXPECT_LT((info.header.common_from_scan - g.header.common_from_scan).norm(), 1e-15);
    EXPECT_LT((info.header.scanner_axes - g.header.scanner_axes).norm(), 1e-15);
    size_t kept = 0;
    for (size_t k = 0; k < g.xyz.size(); ++k) {
      if (!g.xyz[k].allFinite()) continue;
      ASSERT_LT(i, d.cloud.size());
      Eigen::Vector3d expect = (g.header.common_from_scan * g.xyz[k].homogeneous()).head<3>();
      // 6 decimals in the file: half a micrometre per coordinate before rotation.
      ASSERT_LT((d.cloud.xyz[i] - expect).norm(), 1e-6) << s << " " << k;
      ASSERT_NEAR(d.cloud.Find("intensity")->values[i], g.intensity[k], 5e-7);
      ASSERT_EQ(d.cloud.Find("scan_index")->values[i], static_cast<double>(s));
      ASSERT_EQ(d.cloud.Find("green")->values[i], g.rgb.empty() ? 0.0 : g.rgb[k][1]);
      ++i;
      ++kept;
    }
    EXPECT_EQ(info.point_count, kept);
    EXPECT_EQ(info.missing, g.xyz.size() - kept);
    EXPECT_GT(info.missing, 0u);
  }
  EXPECT_EQ(i, d.cloud.size());
}

void ExpectError(const std::string& path, int line, const std::string& needle) {
  try {
    ReadPtx(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(PtxTest, NoReturnLinesMayBeNarrowerThanColourLines) {
  const std::string text =
      "1\n3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
      "0 0 0 0.5\n"
      "1 1 1 0.2 10 20 30\n"
      "0 0 0 0 0 0 0\n";
  PtxData d = ReadPtx(Write("mixed.ptx", text));
  ASSERT_EQ(d.cloud.size(), 1u);
  EXPECT_TRUE(d.scans[0].has_rgb);
  EXPECT_EQ(d.scans[0].missing, 2u);
  EXPECT_EQ(d.cloud.Find("blue")->values[0], 30);
}

TEST_F(PtxTest, MalformedFilesNameTheLine) {
  std::string text = kRotated;
  std::string bad = text;
  bad.replace(bad.find("-4 0.5 1 0.25"), 13, "-4 0.5 1");  // a value short
  ExpectError(Write("short.ptx", bad), 13, "4 (x y z i) or 7");
  bad = text;
  bad.replace(bad.find("-4 0.5 1 0.25"), 13, "-4 0.5 1 0.25 1 2 3");  // wider than the first
  ExpectError(Write("wide.ptx", bad), 13, "expected 4 values");
  bad = text;
  bad.replace(bad.find("10 20 30 1"), 10, "10 20 30 one");
  ExpectError(Write("nan.ptx", bad), 10, "not a number");
  bad = text;
  bad.replace(bad.find("10 20 30 1"), 10, "10 20 30 2");
  ExpectError(Write("affine.ptx", bad), 10, "not affine");
  ExpectError(Write("cut.ptx", text.substr(0, text.find("-4 0.5"))), 13, "ends after 2 of 4");
  ExpectError(Write("cols.ptx", "2.5\n2\n"), 1, "positive integer");
  ExpectError(Write("empty.ptx", "\n\n"), 0, "no scan");
  ExpectError(Write("head.ptx", "2\n2\n0 0 0\n"), 4, "file ends before the scanner axes");
  ExpectError(Path("absent.ptx"), 0, "cannot open");
}

TEST_F(PtxTest, WriterRejectsInconsistentScans) {
  PtxScanGrid g = MakeGrid(4, 3, Eigen::Isometry3d::Identity(), true, 0);
  g.intensity.pop_back();
  EXPECT_THROW(WritePtx(Path("bad.ptx"), {g}), FormatError);
  g = MakeGrid(4, 3, Eigen::Isometry3d::Identity(), false, 0);
  g.xyz[1] = Eigen::Vector3d::Zero();
  EXPECT_THROW(WritePtx(Path("zero.ptx"), {g}), FormatError);
  EXPECT_THROW(WritePtx(Path("none.ptx"), {}), FormatError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace hm::formats
