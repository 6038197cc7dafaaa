// Draco writer: the quantization helper, a round trip through the library, the Debian
// draco_decoder CLI on our file, metadata, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "formats/atomic_file.h"
#include "formats/draco_io.h"
#include "formats/error.h"
#include "formats/ply.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

class DracoTest : public test::TempDirTest {};

// A 60 m x 25 m x 6 m map at UTM magnitudes (where float32 alone would be 0.5 m coarse), with
// the attributes export writes and a point index to match points after Draco's reordering.
PointCloud MakeCloud(size_t n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud c;
  c.position_type = ScalarType::kFloat64;
  c.fields.reserve(16);  // references to fields are held below
  for (size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(691234.5 + 60.0 * u(rng), 5334567.25 + 25.0 * u(rng), 410.0 + 6.0 * u(rng));
  }
  auto& index = c.AddField("index", ScalarType::kUInt32);
  auto& r = c.AddField("red", ScalarType::kUInt8);
  auto& g = c.AddField("green", ScalarType::kUInt8);
  auto& b = c.AddField("blue", ScalarType::kUInt8);
  auto& intensity = c.AddField("intensity", ScalarType::kUInt16);
  auto& scan = c.AddField("scan_id", ScalarType::kUInt16);
  auto& t = c.AddField("gps_time", ScalarType::kFloat64);
  for (size_t i = 0; i < n; ++i) {
    index.values[i] = static_cast<double>(i);
    r.values[i] = static_cast<double>(i % 256);
    g.values[i] = static_cast<double>((3 * i) % 256);
    b.values[i] = static_cast<double>((i / 256) % 256);
    intensity.values[i] = static_cast<double>((17 * i) % 4096);
    scan.values[i] = static_cast<double>(i / 5000);
    t.values[i] = 1.7e9 + 1e-4 * static_cast<double>(i);
  }
  return c;
}

TEST(DracoBits, SmallestBitsMeetingTheBound) {
  // 100 m at 1 mm: 2^b - 1 >= 50000 -> 16 bits.
  EXPECT_EQ(DracoPositionBits(100.0, 0.001), 16);
  for (double extent : {0.5, 7.0, 60.0, 850.0, 12000.0}) {
    int b = DracoPositionBits(extent, 0.001);
    ASSERT_GT(b, 0) << extent;
    EXPECT_LE(DracoQuantizationError(extent, b), 0.001) << extent;
    if (b > 1) {
      EXPECT_GT(DracoQuantizationError(extent, b - 1), 0.001) << extent;
    }
  }
  EXPECT_EQ(DracoPositionBits(1e7, 1e-6), -1);  // beyond Draco's 30 bits
}

TEST_F(DracoTest, LibraryRoundTripWithinBoundAndLosslessAttributes) {
  PointCloud in = MakeCloud(50000);
  DracoWriteOptions opt;
  opt.max_position_error = 0.001;
  opt.metadata["crs_wkt"] = "PROJCS[\"WGS 84 / UTM zone 32N\"]";
  opt.metadata["session"] = "2026-12-12";
  DracoSummary s = WriteDraco(Path("map.drc"), in, opt);
  EXPECT_EQ(s.points, in.size());
  EXPECT_LE(s.position_error_bound, 0.001);
  EXPECT_EQ(s.bytes, fs::file_size(Path("map.drc")));
  DracoData d = ReadDraco(Path("map.drc"));
  ASSERT_EQ(d.cloud.size(), in.size());
  EXPECT_EQ(d.offset, s.offset);
  EXPECT_EQ(d.metadata.at("crs_wkt"), opt.metadata["crs_wkt"]);
  EXPECT_EQ(d.metadata.at("session"), "2026-12-12");
  const ScalarField* index = d.cloud.Find("index");
  ASSERT_NE(index, nullptr);
  double worst = 0.0;
  std::vector<bool> seen(in.size(), false);
  for (size_t i = 0; i < d.cloud.size(); ++i) {
    const size_t j = static_cast<size_t>(index->values[i]);
    ASSERT_LT(j, in.size());
    ASSERT_FALSE(seen[j]) << "point " << j << " decoded twice";
    seen[j] = true;
    worst = std::max(worst, (d.cloud.xyz[i] - in.xyz[j]).cwiseAbs().maxCoeff());
    for (const char* name : {"red", "green", "blue", "intensity", "scan_id", "gps_time"}) {
      ASSERT_EQ(d.cloud.Find(name)->values[i], in.Find(name)->values[j]) << name << " " << j;
    }
  }
  EXPECT_LE(worst, s.position_error_bound);
  EXPECT_GT(worst, 0.1 * s.position_error_bound) << "suspiciously exact: was it quantized?";
}

TEST_F(DracoTest, DebianDecoderReadsOurFileWithinTheBound) {
  ASSERT_EQ(std::system("command -v draco_decoder > /dev/null"), 0)
      << "draco_decoder is not installed (Debian package draco); it is required by this test";
  PointCloud in = MakeCloud(20000);
  DracoWriteOptions opt;
  opt.max_position_error = 0.001;
  DracoSummary s = WriteDraco(Path("map.drc"), in, opt);
  const std::string cmd = "draco_decoder -i " + Path("map.drc") + " -o " + Path("map.ply") + " > " +
                          Path("dec.log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadFile(Path("dec.log"));
  PlyData ply = ReadPly(Path("map.ply"));
  ASSERT_EQ(ply.cloud.size(), in.size());
  // The CLI knows nothing of our offset (positions are stored relative to it) nor of the index
  // attribute; its point order is the library's, which the index maps back to the input.
  DracoData lib = ReadDraco(Path("map.drc"));
  const ScalarField* index = lib.cloud.Find("index");
  double worst = 0.0;
  for (size_t i = 0; i < ply.cloud.size(); ++i) {
    Eigen::Vector3d p = ply.cloud.xyz[i] + s.offset;
    const size_t j = static_cast<size_t>(index->values[i]);
    worst = std::max(worst, (p - in.xyz[j]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, opt.max_position_error);
  ASSERT_NE(ply.cloud.Find("red"), nullptr) << "colour lost";
}

TEST_F(DracoTest, ExplicitBitsReportTheirBound) {
  PointCloud in = MakeCloud(5000);
  DracoWriteOptions opt;
  opt.position_bits = 9;
  DracoSummary s = WriteDraco(Path("coarse.drc"), in, opt);
  EXPECT_EQ(s.position_bits, 9);
  EXPECT_GT(s.position_error_bound, 0.05);  // 60 m / 2 / 511
  DracoData d = ReadDraco(Path("coarse.drc"));
  const ScalarField* index = d.cloud.Find("index");
  for (size_t i = 0; i < d.cloud.size(); ++i) {
    const size_t j = static_cast<size_t>(index->values[i]);
    ASSERT_LE((d.cloud.xyz[i] - in.xyz[j]).cwiseAbs().maxCoeff(), s.position_error_bound);
  }
}

TEST_F(DracoTest, BadInputIsRejected) {
  EXPECT_THROW(WriteDraco(Path("e.drc"), PointCloud(), DracoWriteOptions()), FormatError);
  DracoWriteOptions reserved;
  reserved.metadata["georeference_offset"] = "0";
  EXPECT_THROW(WriteDraco(Path("r.drc"), MakeCloud(10), reserved), FormatError);
  EXPECT_TRUE(fs::is_empty(dir_));
  WriteFileAtomic(Path("junk.drc"), "DRACO but not really");
  try {
    ReadDraco(Path("junk.drc"));
    ADD_FAILURE() << "junk decoded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.drc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hm::formats
