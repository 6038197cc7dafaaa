// `hybridmap convert`, run as a binary: real E57 files of other writers to LAS, PLY, Draco and
// E57 with exact counts and bounds, colour kept, round trips, clear errors, nothing left
// behind on failure, and --help.
#include <gtest/gtest.h>

#include <filesystem>

#include "formats/draco_io.h"
#include "formats/e57.h"
#include "formats/las.h"
#include "formats/ply.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

namespace fs = std::filesystem;

std::string Data(const std::string& name) { return test::SourceDir() + "/tests/data/e57/" + name; }

TEST(Convert, E57ToLasKeepsEveryPointWithinTheScale) {
  test::TempDir d("convert-las");
  const auto r = test::RunHybridmap("convert " + Data("bunnyInt32.e57") + " " + (d / "b.las"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("30571 points"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bbox [-0.094689, 0.040011, -0.061873] .. [0.061009, 0.187321"),
            std::string::npos)
      << r.output;
  const formats::E57Data e = formats::ReadE57(Data("bunnyInt32.e57"));
  const formats::LasData l = formats::ReadLas(d / "b.las");
  ASSERT_EQ(l.cloud.size(), 30571u);
  for (size_t i = 0; i < l.cloud.size(); ++i) {
    ASSERT_LE((l.cloud.xyz[i] - e.cloud.xyz[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << i;
  }
}

// LAZ is the same records as LAS, compressed: E57 -> LAZ and E57 -> LAS read back identically,
// and LAZ -> LAS gives the same points again.
TEST(Convert, E57ToLazEqualsE57ToLasPointForPoint) {
  test::TempDir d("convert-laz");
  ASSERT_EQ(test::RunHybridmap("convert " + Data("bunnyInt32.e57") + " " + (d / "b.las")).exit_code,
            0);
  const auto r = test::RunHybridmap("convert " + Data("bunnyInt32.e57") + " " + (d / "b.laz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("30571 points"), std::string::npos) << r.output;
  ASSERT_EQ(test::RunHybridmap("convert " + (d / "b.laz") + " " + (d / "c.las")).exit_code, 0);
  const formats::LasData las = formats::ReadLas(d / "b.las");
  const formats::LasData laz = formats::ReadLas(d / "b.laz");
  const formats::LasData back = formats::ReadLas(d / "c.las");
  EXPECT_GT(laz.header.laz_chunk_points, 0u);
  ASSERT_EQ(laz.cloud.size(), las.cloud.size());
  ASSERT_EQ(back.cloud.size(), las.cloud.size());
  for (size_t i = 0; i < las.cloud.size(); ++i) {
    ASSERT_EQ(laz.cloud.xyz[i], las.cloud.xyz[i]) << i;
    ASSERT_EQ(back.cloud.xyz[i], las.cloud.xyz[i]) << i;
  }
  EXPECT_LT(std::filesystem::file_size(d / "b.laz"), std::filesystem::file_size(d / "b.las"));
}

TEST(Convert, ColourSurvivesE57ToPlyDracoAndBack) {
  test::TempDir d("convert-colour");
  const formats::E57Data e = formats::ReadE57(Data("ColouredCubeFloat.e57"));
  ASSERT_EQ(test::RunHybridmap("convert " + Data("ColouredCubeFloat.e57") + " " + (d / "c.ply"))
                .exit_code,
            0);
  const formats::PlyData p = formats::ReadPly(d / "c.ply");
  ASSERT_EQ(p.cloud.size(), 7680u);
  ASSERT_NE(p.cloud.Find("red"), nullptr);
  for (size_t i = 0; i < p.cloud.size(); ++i) {
    ASSERT_EQ(p.cloud.xyz[i], e.cloud.xyz[i]) << i;  // float64 PLY keeps the floats exactly
    ASSERT_EQ(257 * p.cloud.Find("red")->values[i], e.cloud.Find("red")->values[i]) << i;
    ASSERT_EQ(257 * p.cloud.Find("blue")->values[i], e.cloud.Find("blue")->values[i]) << i;
  }
  // PLY -> E57 (ours) -> Draco: the same colours, positions within resolution + Draco bound.
  ASSERT_EQ(test::RunHybridmap("convert " + (d / "c.ply") + " " + (d / "c.e57")).exit_code, 0);
  const formats::E57Data ours = formats::ReadE57(d / "c.e57");
  ASSERT_EQ(ours.cloud.size(), 7680u);
  for (size_t i = 0; i < ours.cloud.size(); ++i) {
    ASSERT_LE((ours.cloud.xyz[i] - e.cloud.xyz[i]).cwiseAbs().maxCoeff(), 0.5e-4 + 1e-9) << i;
    ASSERT_EQ(ours.cloud.Find("green")->values[i], e.cloud.Find("green")->values[i]) << i;
  }
  const auto r = test::RunHybridmap("convert " + (d / "c.e57") + " " + (d / "c.drc"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const formats::DracoData dr = formats::ReadDraco(d / "c.drc");
  ASSERT_EQ(dr.cloud.size(), 7680u);
  EXPECT_NE(dr.cloud.Find("red"), nullptr);
}

TEST(Convert, LasToE57ToLasRoundTrip) {
  test::TempDir d("convert-rt");
  formats::PointCloud c;
  c.position_type = formats::ScalarType::kFloat64;
  for (int i = 0; i < 5000; ++i) {
    c.xyz.emplace_back(691200.0 + 0.013 * i, 5334500.0 - 0.007 * i, 410.0 + 0.001 * (i % 997));
  }
  auto& in = c.AddField("intensity", formats::ScalarType::kUInt16);
  auto& red = c.AddField("red", formats::ScalarType::kUInt16);
  auto& t = c.AddField("gps_time", formats::ScalarType::kFloat64);
  for (int i = 0; i < 5000; ++i) {
    in.values[size_t(i)] = (i * 37) % 65536;
    red.values[size_t(i)] = 257.0 * (i % 256);
    t.values[size_t(i)] = 1.0e5 + 0.001 * i;
  }
  formats::WriteLas(d / "a.las", c, formats::LasWriteOptions{});
  ASSERT_EQ(test::RunHybridmap("convert " + (d / "a.las") + " " + (d / "a.e57")).exit_code, 0);
  ASSERT_EQ(test::RunHybridmap("convert " + (d / "a.e57") + " " + (d / "b.las")).exit_code, 0);
  const formats::LasData a = formats::ReadLas(d / "a.las"), b = formats::ReadLas(d / "b.las");
  ASSERT_EQ(b.cloud.size(), a.cloud.size());
  for (size_t i = 0; i < a.cloud.size(); ++i) {
    // Millimetre LAS coordinates are multiples of the 0.1 mm E57 step: exact.
    ASSERT_LE((a.cloud.xyz[i] - b.cloud.xyz[i]).cwiseAbs().maxCoeff(), 1e-6) << i;
    ASSERT_EQ(a.cloud.Find("intensity")->values[i], b.cloud.Find("intensity")->values[i]) << i;
    ASSERT_EQ(a.cloud.Find("red")->values[i], b.cloud.Find("red")->values[i]) << i;
    ASSERT_NEAR(a.cloud.Find("gps_time")->values[i], b.cloud.Find("gps_time")->values[i], 1e-6);
  }
}

TEST(Convert, BadInputIsExit1NamingTheFileAndLeavesNothing) {
  test::TempDir d("convert-bad");
  auto r = test::RunHybridmap("convert " + Data("bad-crc.e57") + " " + (d / "x.las"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad-crc.e57: page 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("CRC-32C mismatch"), std::string::npos) << r.output;
  r = test::RunHybridmap("convert " + Data("InvalidCVHeader.e57") + " " + (d / "x.las"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("InvalidCVHeader.e57: data3D[0].points binary section"),
            std::string::npos)
      << r.output;
  r = test::RunHybridmap("convert " + (d / "absent.e57") + " " + (d / "x.las"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("absent.e57: cannot open"), std::string::npos) << r.output;
  EXPECT_EQ(test::RunHybridmap("convert " + Data("bunnyInt32.e57") + " " + (d / "x.xyz")).exit_code,
            2);
  EXPECT_EQ(test::RunHybridmap("convert a.txt " + (d / "x.las")).exit_code, 2);
  EXPECT_EQ(test::RunHybridmap("convert " + Data("bunnyInt32.e57") + " " + (d / "x.pcd")).exit_code,
            2);  // PCD is read, not written
  EXPECT_TRUE(fs::is_empty(d.path())) << "a failed convert left a file";
}

TEST(Convert, HelpListsTheFormatsAndOptions) {
  const auto r = test::RunHybridmap("convert --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {".e57", ".ptx", ".las", ".ply", ".pcd", ".drc", "[read]", "[write]",
                        "e57_resolution_m", "las_scale_m", "Exit codes"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << "help lacks '" << s << "':\n" << r.output;
  }
  EXPECT_NE(test::RunHybridmap("--help").output.find("convert"), std::string::npos);
}

}  // namespace
}  // namespace hm
