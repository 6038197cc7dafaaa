// LAS 1.4 writer and reader: round trip, the R15 header rules, streaming, bad input, a legacy
// PDRF 3 file, and an independent reader (@loaders.gl/las under node).
#include "formats/las.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

// A projected CRS in OGC 2001 WKT (UTM 32N on WGS 84) as the export stage would pass it.
const char kWkt[] =
    "PROJCS[\"WGS 84 / UTM zone 32N\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS "
    "84\",6378137,298.257223563]],PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],"
    "PROJECTION[\"Transverse_Mercator\"],PARAMETER[\"latitude_of_origin\",0],PARAMETER["
    "\"central_meridian\",9],PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\","
    "500000],PARAMETER[\"false_northing\",0],UNIT[\"metre\",1],AUTHORITY[\"EPSG\",\"32632\"]]";

class LasTest : public test::TempDirTest {};

// Points scattered in a 40 m x 30 m x 8 m room placed at UTM-like coordinates, with every
// PDRF 7 attribute varied.
PointCloud MakeCloud(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud c;
  c.position_type = ScalarType::kFloat64;
  c.fields.reserve(16);  // references to fields are held below
  for (size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(512345.678 + 40.0 * u(rng), 5123456.789 + 30.0 * u(rng),
                       231.5 + 8.0 * u(rng));
  }
  auto& intensity = c.AddField("intensity", ScalarType::kUInt16);
  auto& ret = c.AddField("return_number", ScalarType::kUInt8);
  auto& nret = c.AddField("number_of_returns", ScalarType::kUInt8);
  auto& cls = c.AddField("classification", ScalarType::kUInt8);
  auto& src = c.AddField("point_source_id", ScalarType::kUInt16);
  auto& t = c.AddField("gps_time", ScalarType::kFloat64);
  auto& angle = c.AddField("scan_angle_deg", ScalarType::kFloat32);
  auto& r = c.AddField("red", ScalarType::kUInt8);
  auto& g = c.AddField("green", ScalarType::kUInt8);
  auto& b = c.AddField("blue", ScalarType::kUInt8);
  for (size_t i = 0; i < n; ++i) {
    intensity.values[i] = static_cast<double>(i % 65536);
    nret.values[i] = 1 + i % 3;
    ret.values[i] = 1 + (i / 3) % static_cast<size_t>(nret.values[i]);
    cls.values[i] = static_cast<double>(i % 19);
    src.values[i] = static_cast<double>(i / 100);
    t.values[i] = 1000.0 + 1e-5 * static_cast<double>(i);
    angle.values[i] = -45.0 + 0.006 * static_cast<double>(i % 15000);
    r.values[i] = static_cast<double>(i % 256);
    g.values[i] = static_cast<double>((i * 7) % 256);
    b.values[i] = 255.0 - static_cast<double>(i % 256);
  }
  return c;
}

std::string Slurp(const std::string& path) { return ReadFile(path); }

template <typename T>
T At(const std::string& bytes, size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return v;
}

TEST_F(LasTest, RoundTripKeepsEveryAttribute) {
  PointCloud in = MakeCloud(5000, 1);
  LasWriteOptions opt;
  opt.wkt = kWkt;
  LasSummary s = WriteLas(Path("a.las"), in, opt);
  EXPECT_EQ(s.point_count, in.size());
  LasData out = ReadLas(Path("a.las"));
  ASSERT_EQ(out.cloud.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_LE(std::fabs(out.cloud.xyz[i][k] - in.xyz[i][k]), 0.5 * opt.scale + 1e-9) << i;
    }
  }
  for (const char* name : {"intensity", "return_number", "number_of_returns", "classification",
                           "point_source_id", "gps_time"}) {
    const ScalarField* a = in.Find(name);
    const ScalarField* b = out.cloud.Find(name);
    ASSERT_NE(b, nullptr) << name;
    for (size_t i = 0; i < in.size(); ++i) ASSERT_EQ(a->values[i], b->values[i]) << name << i;
  }
  const ScalarField* angle = out.cloud.Find("scan_angle_deg");
  const ScalarField* red = out.cloud.Find("red");
  const ScalarField* blue = out.cloud.Find("blue");
  ASSERT_TRUE(angle && red && blue);
  for (size_t i = 0; i < in.size(); ++i) {
    ASSERT_NEAR(angle->values[i], in.Find("scan_angle_deg")->values[i], 0.0031);
    ASSERT_EQ(red->values[i], in.Find("red")->values[i] * 257);  // 8-bit -> 16-bit
    ASSERT_EQ(blue->values[i], in.Find("blue")->values[i] * 257);
  }
  EXPECT_EQ(out.header.wkt, kWkt);
}

TEST_F(LasTest, HeaderFollowsR15Rules) {
  PointCloud in = MakeCloud(3000, 2);
  LasWriteOptions opt;
  opt.wkt = kWkt;
  opt.time_type = LasTimeType::kAdjustedStandardGpsTime;
  opt.offset = Eigen::Vector3d(512345.6784, 5123456.0, 200.00049);  // not on the lattice
  WriteLas(Path("h.las"), in, opt);
  LasData d = ReadLas(Path("h.las"));
  const LasHeader& h = d.header;
  EXPECT_EQ(h.version_major, 1);
  EXPECT_EQ(h.version_minor, 4);
  EXPECT_EQ(h.header_size, 375);
  EXPECT_EQ(h.point_format, 7);
  EXPECT_EQ(h.record_length, 36);
  EXPECT_TRUE(h.global_encoding & (1u << 4)) << "WKT bit";
  EXPECT_TRUE(h.global_encoding & 1u) << "adjusted standard GPS time bit";
  // Legacy counts are zero for PDRF 6-10; the 64-bit counts carry the numbers.
  EXPECT_EQ(h.legacy_point_count, 0u);
  for (uint32_t n : h.legacy_points_by_return) EXPECT_EQ(n, 0u);
  EXPECT_EQ(h.point_count, in.size());
  std::array<uint64_t, 15> by_return{};
  for (double r : in.Find("return_number")->values) ++by_return[static_cast<int>(r) - 1];
  for (int i = 0; i < 15; ++i) EXPECT_EQ(h.points_by_return[i], by_return[i]) << i;
  // Exactly one CRS record, holding the caller's WKT.
  EXPECT_EQ(h.wkt_record_count, 1);
  EXPECT_EQ(h.vlrs.size(), 1u);
  // Offsets on multiples of the scale; bbox equal to the stored data.
  Eigen::Vector3d lo = d.cloud.xyz[0], hi = d.cloud.xyz[0];
  for (const auto& p : d.cloud.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (int k = 0; k < 3; ++k) {
    double steps = h.offset[k] / h.scale[k];
    EXPECT_NEAR(steps, std::round(steps), 1e-6) << "offset " << k;
    EXPECT_EQ(h.scale[k], 0.001);
    EXPECT_EQ(h.min[k], lo[k]) << k;
    EXPECT_EQ(h.max[k], hi[k]) << k;
  }
  // The same rules straight from the bytes, independently of the reader.
  std::string raw = Slurp(Path("h.las"));
  EXPECT_EQ(raw.substr(0, 4), "LASF");
  EXPECT_EQ(At<uint8_t>(raw, 104), 7);
  EXPECT_EQ(At<uint32_t>(raw, 107), 0u);
  EXPECT_EQ(At<uint64_t>(raw, 247), in.size());
  EXPECT_EQ(At<uint32_t>(raw, 100), 1u);  // one VLR
  EXPECT_EQ(raw.substr(375 + 2, 15), "LASF_Projection");
  EXPECT_EQ(At<uint16_t>(raw, 375 + 18), 2112);
  EXPECT_EQ(raw.size(), At<uint32_t>(raw, 96) + 36 * in.size());
}

TEST_F(LasTest, StreamedChunksEqualOneShot) {
  PointCloud in = MakeCloud(10000, 3);
  LasWriteOptions opt;
  opt.wkt = kWkt;
  WriteLas(Path("one.las"), in, opt);
  LasWriter w(Path("chunks.las"), opt);
  for (size_t begin = 0; begin < in.size(); begin += 777) {
    PointCloud part;
    size_t end = std::min(in.size(), begin + 777);
    part.xyz.assign(in.xyz.begin() + begin, in.xyz.begin() + end);
    for (const ScalarField& f : in.fields) {
      part.fields.push_back({f.name, f.type, {f.values.begin() + begin, f.values.begin() + end}});
    }
    w.Write(part);
  }
  EXPECT_FALSE(fs::exists(Path("chunks.las"))) << "visible before Close()";
  w.Close();
  EXPECT_EQ(Slurp(Path("one.las")), Slurp(Path("chunks.las")));
}

TEST_F(LasTest, LocalFrameWritesNoCrsRecord) {
  PointCloud in = MakeCloud(10, 4);
  WriteLas(Path("local.las"), in, LasWriteOptions());
  LasHeader h = ReadLasHeader(Path("local.las"));
  EXPECT_EQ(h.vlrs.size(), 0u);
  EXPECT_EQ(h.wkt_record_count, 0);
  EXPECT_EQ(h.offset_to_points, 375u);
  // Automatic offset: first chunk's minimum floored to a whole metre.
  double min_x = in.xyz[0].x();
  for (const auto& p : in.xyz) min_x = std::min(min_x, p.x());
  EXPECT_EQ(h.offset[0], std::floor(min_x));
}

TEST_F(LasTest, EmptyCloudIsAValidFile) {
  WriteLas(Path("empty.las"), PointCloud(), LasWriteOptions());
  LasData d = ReadLas(Path("empty.las"));
  EXPECT_EQ(d.header.point_count, 0u);
  EXPECT_EQ(d.cloud.size(), 0u);
}

void ExpectFormatError(const std::string& path, const std::string& needle) {
  try {
    ReadLas(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(LasTest, BadFilesAreRejectedWithTheReason) {
  PointCloud in = MakeCloud(100, 5);
  LasWriteOptions opt;
  opt.wkt = kWkt;
  WriteLas(Path("good.las"), in, opt);
  std::string raw = Slurp(Path("good.las"));
  WriteFileAtomic(Path("cut.las"), raw.substr(0, raw.size() - 10));
  ExpectFormatError(Path("cut.las"), "truncated point data");
  WriteFileAtomic(Path("short.las"), raw.substr(0, 200));
  ExpectFormatError(Path("short.las"), "truncated");
  WriteFileAtomic(Path("vlr.las"), raw.substr(0, 400));
  ExpectFormatError(Path("vlr.las"), "VLR 0");
  std::string bad = raw;
  bad[0] = 'X';
  WriteFileAtomic(Path("sig.las"), bad);
  ExpectFormatError(Path("sig.las"), "signature");
  bad = raw;
  bad[104] = 4;  // waveform format: not supported
  WriteFileAtomic(Path("pdrf.las"), bad);
  ExpectFormatError(Path("pdrf.las"), "unsupported point data record format 4");
  bad = raw;
  bad[104] = static_cast<char>(0x87);  // LAZ marks the format byte with bit 7
  WriteFileAtomic(Path("laz.las"), bad);
  ExpectFormatError(Path("laz.las"), "LAZ");
}

TEST_F(LasTest, WriterRejectsUnrepresentablePointsAndLeavesNothing) {
  PointCloud in = MakeCloud(10, 6);
  in.xyz[7].x() += 3.0e6;  // 3000 km from the offset: beyond int32 at 1 mm
  EXPECT_THROW(WriteLas(Path("far.las"), in, LasWriteOptions()), FormatError);
  EXPECT_TRUE(fs::is_empty(dir_)) << "a failed write left a file behind";
  in = MakeCloud(10, 6);
  in.Find("return_number")->values[3] = 0;
  EXPECT_THROW(WriteLas(Path("ret.las"), in, LasWriteOptions()), FormatError);
  LasWriteOptions bad;
  bad.scale = 0.0;
  EXPECT_THROW(LasWriter(Path("s.las"), bad), FormatError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(LasTest, RejectedChunkLeavesHeaderConsistent) {
  LasWriter w(Path("partial.las"), LasWriteOptions());
  PointCloud good = MakeCloud(100, 8);
  w.Write(good);
  PointCloud bad = MakeCloud(100, 9);
  bad.xyz[50].z() = -1.0e7;  // a new minimum, then rejected
  EXPECT_THROW(w.Write(bad), FormatError);
  w.Write(good);
  LasSummary s = w.Close();
  LasData d = ReadLas(Path("partial.las"));
  EXPECT_EQ(s.point_count, 200u);
  EXPECT_EQ(d.header.point_count, 200u);
  EXPECT_EQ(
      d.header.points_by_return[0] + d.header.points_by_return[1] + d.header.points_by_return[2],
      200u);
  double min_z = d.cloud.xyz[0].z();
  for (const auto& p : d.cloud.xyz) min_z = std::min(min_z, p.z());
  EXPECT_EQ(d.header.min.z(), min_z);
}

// A LAS 1.2 PDRF 3 file built byte by byte (as older TLS software writes), read back.
TEST_F(LasTest, ReadsLegacyFormat3) {
  std::string h(227, '\0');
  std::memcpy(&h[0], "LASF", 4);
  h[24] = 1;
  h[25] = 2;
  auto put16 = [&h](size_t o, uint16_t v) { std::memcpy(&h[o], &v, 2); };
  auto put32 = [&h](size_t o, uint32_t v) { std::memcpy(&h[o], &v, 4); };
  auto putd = [&h](size_t o, double v) { std::memcpy(&h[o], &v, 8); };
  put16(94, 227);
  put32(96, 227);
  h[104] = 3;
  put16(105, 34);
  put32(107, 2);
  for (int k = 0; k < 3; ++k) {
    putd(131 + 8 * k, 0.01);
    putd(155 + 8 * k, 100.0 * (k + 1));
  }
  std::string pts;
  for (int i = 0; i < 2; ++i) {
    std::string r(34, '\0');
    int32_t xyz[3] = {10 + i, -20, 30};
    std::memcpy(&r[0], xyz, 12);
    uint16_t inten = 500;
    std::memcpy(&r[12], &inten, 2);
    r[14] = static_cast<char>(1 | (2 << 3) | 0x40);  // return 1 of 2, positive direction
    r[15] = static_cast<char>(6 | 0x20);             // building, synthetic
    r[16] = static_cast<char>(-12);                  // scan angle rank, degrees
    double t = 12.5 + i;
    std::memcpy(&r[20], &t, 8);
    uint16_t rgb[3] = {1000, 2000, 3000};
    std::memcpy(&r[28], rgb, 6);
    pts += r;
  }
  WriteFileAtomic(Path("old.las"), h + pts);
  LasData d = ReadLas(Path("old.las"));
  ASSERT_EQ(d.cloud.size(), 2u);
  EXPECT_NEAR(d.cloud.xyz[1].x(), 100.11, 1e-9);
  EXPECT_NEAR(d.cloud.xyz[1].y(), 199.80, 1e-9);
  EXPECT_NEAR(d.cloud.xyz[1].z(), 300.30, 1e-9);
  EXPECT_EQ(d.cloud.Find("number_of_returns")->values[0], 2);
  EXPECT_EQ(d.cloud.Find("classification")->values[0], 6);
  EXPECT_EQ(d.cloud.Find("classification_flags")->values[0], 1);
  EXPECT_EQ(d.cloud.Find("scan_direction")->values[0], 1);
  EXPECT_EQ(d.cloud.Find("scan_angle_deg")->values[0], -12);
  EXPECT_EQ(d.cloud.Find("gps_time")->values[1], 13.5);
  EXPECT_EQ(d.cloud.Find("green")->values[1], 2000);
}

// The independent reader. Node 20 and tests/support/node_modules (npm ci) are required: CI
// installs them, so their absence is a failure, not a skip.
TEST_F(LasTest, IndependentReaderAgrees) {
  const std::string support = std::string(HM_SOURCE_DIR) + "/tests/support";
  ASSERT_EQ(std::system("node --version > /dev/null 2>&1"), 0)
      << "node is not installed (Debian package nodejs, >= 20); it is required by this test";
  ASSERT_TRUE(fs::exists(support + "/node_modules/@loaders.gl/las"))
      << "@loaders.gl/las is missing: run `npm ci` in " << support << " (make deps does)";
  PointCloud in = MakeCloud(20000, 7);
  LasWriteOptions opt;
  opt.wkt = kWkt;
  WriteLas(Path("map.las"), in, opt);
  const std::string json_path = Path("check.json");
  const std::string cmd = "node " + support + "/las_check.mjs " + Path("map.las") + " " +
                          std::to_string(in.size()) + " > " + json_path + " 2> " +
                          Path("check.err");
  int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << "las_check.mjs failed: " << ReadFile(Path("check.err"));
  nlohmann::json j = nlohmann::json::parse(ReadFile(json_path));
  EXPECT_EQ(j["version"], "1.4");
  EXPECT_EQ(j["point_format"], 7);
  EXPECT_EQ(j["count"].get<uint64_t>(), in.size());
  // Every point, in file order, within half the scale of what we were given.
  ASSERT_EQ(j["first"].size(), in.size());
  ASSERT_EQ(j["first_colors"].size(), in.size());
  EXPECT_TRUE(j["has_color"].get<bool>());
  Eigen::Vector3d lo = in.xyz[0], hi = in.xyz[0];
  for (size_t i = 0; i < in.size(); ++i) {
    lo = lo.cwiseMin(in.xyz[i]);
    hi = hi.cwiseMax(in.xyz[i]);
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(j["first"][i][k].get<double>(), in.xyz[i][k], 0.5 * opt.scale + 1e-9) << i;
    }
    // The loader scales 16-bit colour back to 8 bit.
    ASSERT_EQ(j["first_colors"][i][0].get<int>(), static_cast<int>(in.Find("red")->values[i]));
    ASSERT_EQ(j["first_colors"][i][1].get<int>(), static_cast<int>(in.Find("green")->values[i]));
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j["min"][k].get<double>(), lo[k], 0.5 * opt.scale + 1e-9);
    EXPECT_NEAR(j["max"][k].get<double>(), hi[k], 0.5 * opt.scale + 1e-9);
  }
  EXPECT_EQ(j["crs"]["wkt_records"], 1);
  EXPECT_EQ(j["crs"]["wkt"], kWkt);
  EXPECT_TRUE(j["crs"]["global_encoding"].get<int>() & 16);
}

}  // namespace
}  // namespace hm::formats
