// LAZ (LASzip layered chunked, PDRF 7): the entropy coder on its own, our reader against our
// writer, the file layout, bad input, and laz-perf (the reference decoder, under node)
// decoding our file to the records of the same cloud written as LAS.
#include "formats/laz.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/laz_coder.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

class LazTest : public test::TempDirTest {};

// A scan-like cloud with every PDRF 7 field varied: a sweeping line with noise, multiple
// returns, four scanner channels switching in runs and at random, GPS time with repeats, steps,
// jumps and reversals, classes, flags, colour both grey and not.
PointCloud MakeCloud(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud c;
  c.position_type = ScalarType::kFloat64;
  c.fields.reserve(16);
  // The 15 fields of PDRF 7 beside xyz, in this order.
  std::istringstream names(
      "intensity return_number number_of_returns classification classification_flags "
      "scanner_channel scan_direction edge_of_flight_line user_data scan_angle_deg "
      "point_source_id gps_time red green blue");
  const ScalarType types[] = {ScalarType::kUInt16,  ScalarType::kUInt8,  ScalarType::kUInt8,
                              ScalarType::kUInt8,   ScalarType::kUInt8,  ScalarType::kUInt8,
                              ScalarType::kUInt8,   ScalarType::kUInt8,  ScalarType::kUInt8,
                              ScalarType::kFloat32, ScalarType::kUInt16, ScalarType::kFloat64,
                              ScalarType::kUInt16,  ScalarType::kUInt16, ScalarType::kUInt16};
  c.xyz.resize(n);
  std::string name;
  for (int f = 0; names >> name; ++f) c.AddField(name, types[f]);
  auto v = [&](int f) -> std::vector<double>& { return c.fields[f].values; };
  double t = 250000.0;
  for (size_t i = 0; i < n; ++i) {
    const double a = 0.002 * static_cast<double>(i);
    c.xyz[i] =
        Eigen::Vector3d(512345.0 + 8.0 * std::cos(a) + 0.003 * u(rng),
                        5123456.0 + 8.0 * std::sin(a) + 0.003 * u(rng), 231.5 + 3.0 * u(rng));
    v(0)[i] = rng() % 4 ? std::floor(3000 * u(rng)) : 65535;
    v(2)[i] = 1 + rng() % (i % 500 < 250 ? 1 : 4);
    v(1)[i] = 1 + rng() % static_cast<unsigned>(v(2)[i]);
    v(3)[i] = rng() % 5 ? 2 : rng() % 256;
    v(4)[i] = rng() % 9 ? 0 : rng() % 16;
    v(5)[i] = rng() % 50 ? (i / 333) % 4 : rng() % 4;
    v(6)[i] = (i / 1000) % 2;
    v(7)[i] = rng() % 100 == 0;
    v(8)[i] = rng() % 20 ? 7 : rng() % 256;
    v(9)[i] = std::round((-90.0 + 180.0 * u(rng)) / 0.006) * 0.006;
    v(10)[i] = static_cast<double>(i / 2000) + (rng() % 200 == 0 ? 40000 : 0);
    if (rng() % 3) t += 1e-5 * static_cast<double>(1 + rng() % 4);
    if (i % 7001 == 7000) t += 1.0e6;
    if (i % 5003 == 5002) t -= 3.0;
    v(11)[i] = t;
    const double grey = std::floor(65536 * u(rng));
    const bool colour = rng() % 3 != 0;
    v(12)[i] = grey;
    v(13)[i] = colour ? std::floor(65536 * u(rng)) : grey;
    v(14)[i] = colour ? std::fmod(grey + 300, 65536) : grey;
  }
  return c;
}

LasWriteOptions Options() {
  LasWriteOptions o;
  o.wkt = "LOCAL_CS[\"test\",UNIT[\"metre\",1]]";
  o.time_type = LasTimeType::kAdjustedStandardGpsTime;
  o.offset = Eigen::Vector3d(512000, 5123000, 200);  // else the first Write() chooses it
  return o;
}

void ExpectSameClouds(const LasData& a, const LasData& b) {
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  ASSERT_EQ(a.cloud.fields.size(), b.cloud.fields.size());
  for (size_t i = 0; i < a.cloud.size(); ++i) ASSERT_EQ(a.cloud.xyz[i], b.cloud.xyz[i]) << i;
  for (size_t f = 0; f < a.cloud.fields.size(); ++f) {
    ASSERT_EQ(a.cloud.fields[f].name, b.cloud.fields[f].name);
    for (size_t i = 0; i < a.cloud.size(); ++i) {
      ASSERT_EQ(a.cloud.fields[f].values[i], b.cloud.fields[f].values[i])
          << a.cloud.fields[f].name << " of point " << i;
    }
  }
}

TEST_F(LazTest, ReadsBackExactlyWhatLasHolds) {
  const PointCloud in = MakeCloud(123457, 5);
  LasSummary s_las = WriteLas(Path("a.las"), in, Options());
  LasSummary s_laz = WriteLaz(Path("a.laz"), in, Options(), 10000);
  EXPECT_EQ(s_laz.point_count, in.size());
  EXPECT_EQ(s_laz.min, s_las.min);
  EXPECT_EQ(s_laz.max, s_las.max);
  const LasData las = ReadLas(Path("a.las"));
  const LasData laz = ReadLaz(Path("a.laz"));
  EXPECT_TRUE(laz.header.laz);
  EXPECT_FALSE(las.header.laz);
  EXPECT_EQ(laz.header.laz_chunk_points, 10000u);
  EXPECT_EQ(laz.header.point_format, 7);
  EXPECT_EQ(laz.header.record_length, 36);
  EXPECT_EQ(laz.header.point_count, in.size());
  EXPECT_EQ(laz.header.points_by_return, las.header.points_by_return);
  EXPECT_EQ(laz.header.wkt, las.header.wkt);
  EXPECT_EQ(laz.header.global_encoding, las.header.global_encoding);
  ExpectSameClouds(las, laz);
  // Compression pays even on this noisy cloud with random colour.
  EXPECT_LT(fs::file_size(Path("a.laz")), fs::file_size(Path("a.las")) * 0.7);
  EXPECT_THROW(ReadLaz(Path("a.las")), FormatError);
}

TEST_F(LazTest, StreamedWritesGiveTheSameFileAsOneCall) {
  const PointCloud in = MakeCloud(30011, 9);
  WriteLaz(Path("one.laz"), in, Options(), 4000);
  LasWriteOptions o = Options();
  o.laz_chunk_points = 4000;
  LasWriter w(Path("parts.laz"), o);
  // Uneven parts, none aligned with the chunks.
  size_t begin = 0;
  for (size_t part : {1u, 2999u, 4001u, 17u, 12000u, 10993u}) {
    PointCloud c;
    c.position_type = in.position_type;
    c.xyz.assign(in.xyz.begin() + long(begin), in.xyz.begin() + long(begin + part));
    for (const ScalarField& f : in.fields) {
      ScalarField& g = c.AddField(f.name, f.type);
      g.values.assign(f.values.begin() + long(begin), f.values.begin() + long(begin + part));
    }
    w.Write(c);
    begin += part;
  }
  ASSERT_EQ(begin, in.size());
  w.Close();
  EXPECT_TRUE(ReadFile(Path("one.laz")) == ReadFile(Path("parts.laz")));
}

TEST_F(LazTest, TinyAndEmptyClouds) {
  for (size_t n : {0u, 1u, 2u, 3u, 7u}) {
    for (uint32_t chunk : {1u, 2u, 50000u}) {
      const PointCloud in = MakeCloud(n, unsigned(n + chunk));
      const std::string name = "t" + std::to_string(n) + "_" + std::to_string(chunk);
      WriteLas(Path(name + ".las"), in, Options());
      WriteLaz(Path(name + ".laz"), in, Options(), chunk);
      ExpectSameClouds(ReadLas(Path(name + ".las")), ReadLas(Path(name + ".laz")));
    }
  }
  EXPECT_THROW(WriteLaz(Path("zero.laz"), MakeCloud(3, 1), Options(), 0), FormatError);
}

// Where the LASzip VLR payload and the chunk table start in a file written with Options().
struct Layout {
  size_t vlr_payload, points, table;
};
Layout Locate(const std::string& raw) {
  Layout l{};
  uint32_t offset_to_points;
  std::memcpy(&offset_to_points, raw.data() + 96, 4);
  l.points = offset_to_points;
  l.vlr_payload = raw.find("laszip encoded") - 2 + 54;
  int64_t table;
  std::memcpy(&table, raw.data() + l.points, 8);
  l.table = static_cast<size_t>(table);
  return l;
}

void ExpectError(const std::string& path, const std::string& what) {
  try {
    ReadLas(path);
    ADD_FAILURE() << path << ": no error, expected '" << what << "'";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST_F(LazTest, BrokenFilesFailNamingTheFileAndTheReason) {
  WriteLaz(Path("good.laz"), MakeCloud(25000, 2), Options(), 10000);
  const std::string raw = ReadFile(Path("good.laz"));
  const Layout l = Locate(raw);
  ASSERT_EQ(raw.substr(l.vlr_payload - 54 + 2, 14), "laszip encoded");
  auto variant = [&](const std::string& name, size_t at, const std::string& bytes) {
    std::string b = raw;
    b.replace(at, bytes.size(), bytes);
    WriteFileAtomic(Path(name), b);
    return Path(name);
  };
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<char*>(&v), 4); };
  auto u16 = [](uint16_t v) { return std::string(reinterpret_cast<char*>(&v), 2); };
  ExpectError(variant("compressor.laz", l.vlr_payload, u16(2)), "unsupported compressor version 2");
  ExpectError(variant("item.laz", l.vlr_payload + 34 + 4, u16(2)), "items");
  ExpectError(variant("version.laz", l.table, u32(1)), "wrong chunk table: version 1");
  ExpectError(variant("count.laz", l.table + 4, u32(2)), "wrong chunk table: 2 chunks");
  ExpectError(variant("offset.laz", l.points, std::string(8, '\x7f')), "wrong chunk table");
  // The second chunk's POINT14 XY layer says it is far longer than the chunk.
  const size_t chunk0 = l.points + 8;
  ExpectError(variant("layer.laz", chunk0 + 36 + 4, u32(1u << 30)), "chunk 0 (points 0..9999)");
  // Cut inside the chunks: the chunk table is gone with the tail.
  WriteFileAtomic(Path("cut.laz"), raw.substr(0, l.table - 100));
  ExpectError(Path("cut.laz"), "wrong chunk table");
  // Cut inside the last chunk but keep the offset valid: the table then overruns.
  std::string shifted = raw.substr(0, l.table - 40) + raw.substr(l.table);
  const int64_t new_table = int64_t(l.table - 40);
  shifted.replace(l.points, 8, std::string(reinterpret_cast<const char*>(&new_table), 8));
  WriteFileAtomic(Path("short.laz"), shifted);
  ExpectError(Path("short.laz"), "wrong chunk table: chunk 2 ends");
  // Random damage never crashes or hangs the reader: it either reads or throws FormatError.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    std::string b = raw;
    for (int k = 0; k < 1 + trial % 5; ++k)
      b[l.points + rng() % (b.size() - l.points)] ^= char(1 + rng() % 255);
    WriteFileAtomic(Path("fuzz.laz"), b);
    try {
      ReadLas(Path("fuzz.laz"));
    } catch (const FormatError&) {
    }
  }
}

// A header declaring far more points than the file can hold is refused before the points are
// allocated (it was a std::bad_alloc: 12 billion points are 1.7 TB of cloud).
TEST_F(LazTest, HugeDeclaredPointCountIsRefusedBeforeAllocating) {
  WriteLaz(Path("good.laz"), MakeCloud(25000, 2), Options(), 10000);
  const std::string raw = ReadFile(Path("good.laz"));
  const Layout l = Locate(raw);
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<char*>(&v), 4); };
  auto u64 = [](uint64_t v) { return std::string(reinterpret_cast<char*>(&v), 8); };
  auto variant = [&](const std::string& name, uint32_t chunk_points, uint64_t count) {
    std::string b = raw;
    b.replace(l.vlr_payload + 12, 4, u32(chunk_points));
    b.replace(247, 8, u64(count));
    WriteFileAtomic(Path(name), b);
    return Path(name);
  };
  // Three chunks of 4e9 points, as the chunk table says: each chunk has a few kB.
  ExpectError(variant("huge.laz", 4000000000u, 3 * 4000000000ull - 1),
              "the header declares 11999999999 points, but LAZ chunk 0 would hold 4000000000");
  // A count near 2^64 once wrapped the expected chunk count to 0.
  ExpectError(variant("wrap.laz", 2, ~uint64_t(0)), "wrong chunk table: 3 chunks for");
  ExpectError(variant("many.laz", 10000, 1000000000000ull), "wrong chunk table: 3 chunks for");
  // What the bound allows still reads: 30000 points in the same three chunks is a lie the
  // decoder finds in the data (chunk 2 says it holds 5000).
  ExpectError(variant("more.laz", 10000, 30000), "chunk 2");
  // Identical points compress best; they are far within the bound.
  PointCloud same = MakeCloud(200000, 3);
  for (auto& p : same.xyz) p = same.xyz[0];
  for (ScalarField& f : same.fields) std::fill(f.values.begin(), f.values.end(), f.values[0]);
  WriteLaz(Path("same.laz"), same, Options(), 200000);
  EXPECT_EQ(ReadLaz(Path("same.laz")).cloud.size(), same.size());
  RecordProperty("same_laz_bytes", std::to_string(fs::file_size(Path("same.laz"))));
}

// The LAZ flavours we do not decode are refused by name, and a header whose point count the
// file cannot hold is refused before any memory is taken for the points.
TEST_F(LazTest, OtherFlavoursAndImpossibleCountsAreFormatErrors) {
  WriteLaz(Path("good.laz"), MakeCloud(25000, 2), Options(), 10000);
  const std::string raw = ReadFile(Path("good.laz"));
  const Layout l = Locate(raw);
  auto variant = [&](const std::string& name, std::vector<std::pair<size_t, std::string>> edits) {
    std::string b = raw;
    for (const auto& [at, bytes] : edits) b.replace(at, bytes.size(), bytes);
    WriteFileAtomic(Path(name), b);
    return Path(name);
  };
  auto u16 = [](uint16_t v) { return std::string(reinterpret_cast<char*>(&v), 2); };
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<char*>(&v), 4); };
  auto u64 = [](uint64_t v) { return std::string(reinterpret_cast<char*>(&v), 8); };
  // LASzip's compressor 2 (LAS 1.0-1.3 point formats 0-5), here on a format 3 header.
  ExpectError(variant("compressor2.laz",
                      {{104, std::string(1, char(0x83))}, {105, u16(34)}, {l.vlr_payload, u16(2)}}),
              "unsupported compressor version 2 (pointwise chunked, LAS 1.0-1.3 point formats "
              "0-5) for point format 3; only compressor 3");
  // Point format 8: POINT14 + RGBNIR14 (the NIR channel).
  ExpectError(variant("nir.laz", {{104, std::string(1, char(0x88))},
                                  {105, u16(38)},
                                  {l.vlr_payload + 34 + 6, u16(12) + u16(8)}}),
              "LAZ of point format 8 (RGB + NIR) is not supported, only of formats 6 and 7 "
              "(items POINT14 10/30/v3, RGBNIR14 (NIR) 12/8/v3)");
  // Extra bytes after the items.
  ExpectError(variant("extra.laz", {{l.vlr_payload + 34 + 6, u16(14) + u16(6)}}),
              "BYTE14 (extra bytes) 14/6/v3 for point format 7 are not supported");
  // Formats beyond LAS 1.4's 0-10.
  ExpectError(variant("pdrf14.laz", {{104, std::string(1, char(0x80 | 14))}}),
              "unsupported point data record format 14 (not defined by LAS 1.4");
  // 12.9 billion points in three chunks of 2^32 - 2: the chunk table agrees, the bytes cannot.
  const uint32_t big = 0xFFFFFFFEu;
  ExpectError(variant("huge.laz", {{247, u64(3ull * big)}, {l.vlr_payload + 12, u32(big)}}),
              "the header declares 12884901882 points, but LAZ chunk 0 would hold 4294967294");
  // A plain LAS header declaring 2^60 points: the file's size says it is truncated.
  WriteLas(Path("good.las"), MakeCloud(1000, 2), Options());
  std::string las = ReadFile(Path("good.las"));
  las.replace(247, 8, u64(1ull << 60));
  WriteFileAtomic(Path("huge.las"), las);
  ExpectError(Path("huge.las"), "truncated point data: the header declares 1152921504606846976");
}

// laz-perf, the reference decoder. Node and tests/support/node_modules (npm ci) are required:
// CI installs them, so their absence is a failure, not a skip.
TEST_F(LazTest, LazPerfDecodesEveryPointAsTheLasFileHoldsIt) {
  const std::string support = std::string(HM_SOURCE_DIR) + "/tests/support";
  ASSERT_EQ(std::system("node --version > /dev/null 2>&1"), 0)
      << "node is not installed (Debian package nodejs, >= 20); it is required by this test";
  ASSERT_TRUE(fs::exists(support + "/node_modules/laz-perf"))
      << "laz-perf is missing: run `npm ci` in " << support << " (make deps does)";
  // Three chunks, the last one partial; and a file of one-point chunks.
  const PointCloud in = MakeCloud(110003, 21);
  WriteLas(Path("map.las"), in, Options());
  WriteLaz(Path("map.laz"), in, Options(), 50000);
  const PointCloud few = MakeCloud(5, 4);
  WriteLas(Path("few.las"), few, Options());
  WriteLaz(Path("few.laz"), few, Options(), 1);
  for (const std::string& name : {std::string("map"), std::string("few")}) {
    const std::string cmd = "node " + support + "/laz_check.mjs " + Path(name + ".laz") + " " +
                            Path(name + ".las") + " > " + Path("check.json") + " 2> " +
                            Path("check.err");
    const int rc = std::system(cmd.c_str());
    ASSERT_EQ(rc, 0) << "laz_check.mjs: " << ReadFile(Path("check.err"))
                     << ReadFile(Path("check.json"));
    const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("check.json")));
    EXPECT_EQ(j["point_format"], 7);
    EXPECT_EQ(j["count"].get<uint64_t>(), name == "map" ? in.size() : few.size());
    EXPECT_EQ(j["compared"], j["count"]);
    EXPECT_TRUE(j["identical"].get<bool>()) << j["first_mismatch"].dump();
  }
}

}  // namespace
}  // namespace hm::formats
