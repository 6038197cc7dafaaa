// E57 reader on real files written by other implementations (tests/data/e57: libE57's
// bunnies, libE57Format's cubes, LAStools' las2e57), the broken ones rejected with a clear
// message, and our writer round-tripped through our reader (points within the resolution,
// colour, intensity, time, poses, several scans, page CRCs).
#include "formats/e57.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "formats/atomic_file.h"
#include "formats/e57_internal.h"
#include "formats/error.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

std::string Data(const std::string& name) { return std::string(HM_TEST_DATA_DIR) + "/e57/" + name; }

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300), max = Eigen::Vector3d::Constant(-1e300);
};
Box Bounds(const PointCloud& c) {
  Box b;
  for (const auto& p : c.xyz) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

void ExpectBox(const PointCloud& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
               double tol) {
  const Box b = Bounds(c);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(b.min[k], lo[k], tol) << "axis " << k;
    EXPECT_NEAR(b.max[k], hi[k], tol) << "axis " << k;
  }
}

TEST(E57Read, BunnyFloatAndScaledIntegerAgree) {
  const E57Data d = ReadE57(Data("bunnyDouble.e57"));
  const E57Data i = ReadE57(Data("bunnyInt32.e57"));
  ASSERT_EQ(d.scans.size(), 1u);
  ASSERT_EQ(i.scans.size(), 1u);
  EXPECT_EQ(d.scans[0].record_count, 30571u);
  EXPECT_EQ(d.cloud.size(), 30571u);
  EXPECT_EQ(i.cloud.size(), 30571u);
  EXPECT_EQ(i.scans[0].name, "bunny");
  EXPECT_EQ(i.guid, "{991574D2-854C-4CEF-8CB8-D0132E4BCD0A}");
  ASSERT_TRUE(i.creation_gps_time.has_value());
  EXPECT_NEAR(*i.creation_gps_time, 9.8736541709700918e+008, 1e-3);
  // The independent reader's box (4 digits), and the files' own cartesianBounds (1e-6).
  const Eigen::Vector3d lo(-0.094689, 0.040011, -0.061873), hi(0.061009, 0.187321, 0.058799);
  ExpectBox(d.cloud, lo, hi, 1e-9);
  ExpectBox(i.cloud, lo, hi, 0.51e-6);
  ExpectBox(d.cloud, Eigen::Vector3d(-0.0947, 0.0400, -0.0619),
            Eigen::Vector3d(0.0610, 0.1873, 0.0588), 1e-4);
  // Same bunny twice: the 32-bit ScaledInteger copy rounds the doubles to 1 um.
  double worst = 0;
  for (size_t k = 0; k < d.cloud.size(); ++k) {
    worst = std::max(worst, (d.cloud.xyz[k] - i.cloud.xyz[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 0.5e-6 + 1e-12);
}

TEST(E57Read, ColouredCubesKeepTheirColour) {
  for (const char* name : {"ColouredCubeDouble.e57", "ColouredCubeFloat.e57"}) {
    SCOPED_TRACE(name);
    const E57Data c = ReadE57(Data(name));
    ASSERT_EQ(c.cloud.size(), 7680u);
    ExpectBox(c.cloud, Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), 1e-7);
    const ScalarField* r = c.cloud.Find("red");
    ASSERT_NE(r, nullptr);
    ASSERT_NE(c.cloud.Find("blue"), nullptr);
    EXPECT_TRUE(c.scans[0].has_color);
    // 8-bit colour 0..255 (colorLimits) becomes 0..65535: multiples of 257, not all equal.
    double lo = 1e9, hi = -1;
    for (double v : r->values) {
      EXPECT_EQ(std::fmod(v, 257.0), 0.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_LT(lo, hi);
  }
  // Float and double copies hold the same points and colours.
  const E57Data a = ReadE57(Data("ColouredCubeDouble.e57"));
  const E57Data b = ReadE57(Data("ColouredCubeFloat.e57"));
  for (size_t k = 0; k < a.cloud.size(); ++k) {
    ASSERT_LE((a.cloud.xyz[k] - b.cloud.xyz[k]).norm(), 1e-7) << k;
    ASSERT_EQ(a.cloud.Find("green")->values[k], b.cloud.Find("green")->values[k]) << k;
  }
}

TEST(E57Read, Las2e57SixteenBitColour) {
  const E57Data c = ReadE57(Data("ColourRepresentation.e57"));
  ASSERT_EQ(c.cloud.size(), 153u);
  ExpectBox(c.cloud, Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), 1e-12);
  const ScalarField* g = c.cloud.Find("green");
  ASSERT_NE(g, nullptr);
  double hi = 0;
  for (double v : g->values) hi = std::max(hi, v);
  EXPECT_GT(hi, 255.0);  // 16-bit values survive normalization (not cut to 8 bits)
  EXPECT_EQ(c.scans[0].fields.size(), 9u);  // las:pointSourceId etc. decoded and skipped
}

TEST(E57Read, ZeroPointsIsAValidEmptyScan) {
  const E57Data z = ReadE57(Data("ZeroPoints.e57"));
  ASSERT_EQ(z.scans.size(), 1u);
  EXPECT_EQ(z.scans[0].record_count, 0u);
  EXPECT_EQ(z.cloud.size(), 0u);
}

void ExpectError(const std::string& name, const std::string& part) {
  try {
    ReadE57(Data(name));
    ADD_FAILURE() << name << " accepted";
  } catch (const FormatError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(name), std::string::npos) << w;
    EXPECT_NE(w.find(part), std::string::npos) << w;
  }
}

TEST(E57Read, BrokenFilesGiveClearErrors) {
  ExpectError("bad-crc.e57", "page 0 (bytes 0..1023): CRC-32C mismatch");
  ExpectError("InvalidCVHeader.e57", "section id 182, expected 1 (CompressedVector)");
  ExpectError("ZeroPointsInvalid.e57", "inside the file header");
  ExpectError("empty.e57", "no data3D scan");
  ExpectError("absent.e57", "cannot open");
}

// Every single-byte corruption of a small file is an error or a read, never a crash.
TEST(E57Read, CorruptedCopiesNeverCrash) {
  const std::string bytes = ReadFile(Data("ColourRepresentation.e57"));
  const std::string tmp =
      (fs::temp_directory_path() / ("hm_e57_corrupt_" + std::to_string(::getpid()) + ".e57"))
          .string();
  std::mt19937 rng(7);
  int errors = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::string b = bytes;
    const size_t at = rng() % b.size();
    b[at] = char(b[at] ^ (1 + rng() % 255));
    if (trial % 2 == 1) {
      // Re-seal the page so that the corruption reaches the parsers behind the CRC.
      const size_t page = at / 1024 * 1024;
      const uint32_t crc = e57::Crc32c(reinterpret_cast<const uint8_t*>(b.data() + page), 1020);
      for (int i = 0; i < 4; ++i) b[page + 1020 + i] = char(uint8_t(crc >> (24 - 8 * i)));
    }
    if (trial == 199) b.resize(b.size() - 1024);  // truncated
    std::ofstream(tmp, std::ios::binary | std::ios::trunc)
        .write(b.data(), std::streamsize(b.size()));
    try {
      ReadE57(tmp);
    } catch (const FormatError& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find(tmp), std::string::npos);
    }
  }
  fs::remove(tmp);
  EXPECT_GE(errors, 100);  // at least every unsealed corruption is caught by its page's CRC
}

class E57Write : public test::TempDirTest {};

E57ScanData MakeScan(int n, uint32_t seed, bool rich) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  E57ScanData s;
  s.name = "scan " + std::to_string(seed);
  s.sensor_model = "test";
  for (int i = 0; i < n; ++i) {
    s.xyz.emplace_back(u(rng), u(rng), 0.1 * u(rng));
    if (rich) {
      s.intensity.push_back(float(i % 1000) / 999.0f);
      s.rgb.push_back({uint8_t(i % 256), uint8_t((i * 7) % 256), uint8_t(255 - i % 256)});
      s.time.push_back(1.4e9 + 0.001 * i);
    }
  }
  return s;
}

TEST_F(E57Write, RoundTripSeveralScansWithPoses) {
  E57WriteOptions o;
  o.resolution_m = 1e-4;
  o.guid = "{file-guid}";
  o.coordinate_metadata = "LOCAL_CS[\"test\"]";
  o.creation_gps_time = 1.3e9;
  std::vector<E57ScanData> scans = {MakeScan(70001, 1, true), MakeScan(1000, 2, false),
                                    MakeScan(0, 3, false)};
  scans[0].file_from_scan = Eigen::Translation3d(1000.5, -20.25, 3.0) *
                            Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  scans[1].file_from_scan =
      Eigen::Translation3d(5, 6, 7) * Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ());
  scans[1].guid = "{scan-1}";
  {
    E57Writer w(Path("a.e57"), o);
    for (const auto& s : scans) w.AddScan(s);
    EXPECT_EQ(w.Close() % 1024, 0u);
  }
  const E57Data d = ReadE57(Path("a.e57"));
  EXPECT_EQ(d.guid, "{file-guid}");
  EXPECT_EQ(d.coordinate_metadata, "LOCAL_CS[\"test\"]");
  EXPECT_DOUBLE_EQ(*d.creation_gps_time, 1.3e9);
  ASSERT_EQ(d.scans.size(), 3u);
  EXPECT_EQ(d.scans[1].guid, "{scan-1}");
  EXPECT_EQ(d.scans[0].name, "scan 1");
  EXPECT_EQ(d.scans[0].sensor_model, "test");
  ASSERT_EQ(d.cloud.size(), 71001u);
  const ScalarField* in = d.cloud.Find("intensity");
  const ScalarField* red = d.cloud.Find("red");
  const ScalarField* blue = d.cloud.Find("blue");
  const ScalarField* t = d.cloud.Find("time");
  const ScalarField* si = d.cloud.Find("scan_index");
  ASSERT_TRUE(in && red && blue && t && si);
  size_t k = 0;
  for (size_t s = 0; s < scans.size(); ++s) {
    EXPECT_EQ(d.scans[s].first_point, k);
    EXPECT_EQ(d.scans[s].point_count, scans[s].xyz.size());
    EXPECT_TRUE(d.scans[s].file_from_scan.isApprox(scans[s].file_from_scan, 1e-12));
    for (size_t i = 0; i < scans[s].xyz.size(); ++i, ++k) {
      const Eigen::Vector3d want = scans[s].file_from_scan * scans[s].xyz[i];
      // Half a step per axis, rotated: within sqrt(3)/2 steps, plus float rounding.
      ASSERT_LE((d.cloud.xyz[k] - want).norm(), 0.8661e-4 + 1e-9) << s << " " << i;
      ASSERT_EQ(si->values[k], double(s));
      if (s == 0) {
        ASSERT_FLOAT_EQ(float(in->values[k]), scans[s].intensity[i]);
        ASSERT_EQ(red->values[k], 257.0 * scans[s].rgb[i][0]);
        ASSERT_EQ(blue->values[k], 257.0 * scans[s].rgb[i][2]);
        ASSERT_NEAR(t->values[k], scans[s].time[i], 1e-6);
      } else {
        ASSERT_EQ(red->values[k], 0.0);
      }
    }
  }
  EXPECT_TRUE(ReadE57Info(Path("a.e57")).cloud.xyz.empty());
  EXPECT_EQ(ReadE57Info(Path("a.e57")).scans[0].record_count, 70001u);
}

TEST_F(E57Write, EveryPageHasItsChecksum) {
  E57WriteOptions o;
  o.resolution_m = 1e-3;
  E57Writer w(Path("p.e57"), o);
  w.AddScan(MakeScan(5000, 4, true));
  w.Close();
  const std::string b = ReadFile(Path("p.e57"));
  ASSERT_EQ(b.size() % 1024, 0u);
  for (size_t p = 0; p < b.size(); p += 1024) {
    const auto* page = reinterpret_cast<const uint8_t*>(b.data() + p);
    const uint32_t stored = uint32_t(page[1020]) << 24 | uint32_t(page[1021]) << 16 |
                            uint32_t(page[1022]) << 8 | page[1023];
    ASSERT_EQ(stored, e57::Crc32c(page, 1020)) << "page " << p / 1024;
  }
  EXPECT_EQ(b.substr(0, 8), "ASTM-E57");
}

TEST_F(E57Write, BadInputIsAnErrorAndLeavesNoFile) {
  E57WriteOptions o;
  EXPECT_THROW(E57Writer(Path("r.e57"), o), FormatError);  // no resolution
  o.resolution_m = 1e-4;
  {
    E57Writer w(Path("n.e57"), o);
    E57ScanData s = MakeScan(10, 5, false);
    s.xyz[3].x() = std::nan("");
    EXPECT_THROW(w.AddScan(s), FormatError);
    s = MakeScan(10, 5, true);
    s.rgb.pop_back();
    EXPECT_THROW(w.AddScan(s), FormatError);
  }
  EXPECT_FALSE(fs::exists(Path("n.e57")));
}

// Two posed, coloured scans of ours read by an independent implementation (npm web-e57, the
// Rust e57 crate): the same points (poses applied) and colours, in the same order. Node and
// tests/support/node_modules are required (CI installs them): their absence is a failure.
TEST_F(E57Write, IndependentReaderAgrees) {
  const std::string support = std::string(HM_SOURCE_DIR) + "/tests/support";
  ASSERT_EQ(std::system("node --version > /dev/null 2>&1"), 0) << "node is not installed";
  ASSERT_TRUE(fs::exists(support + "/node_modules/web-e57"))
      << "web-e57 is missing: run `npm ci` in " << support << " (make deps does)";
  E57WriteOptions o;
  o.resolution_m = 1e-4;
  E57Writer w(Path("ours.e57"), o);
  E57ScanData a = MakeScan(3000, 8, true), b = MakeScan(2000, 9, true);
  b.file_from_scan =
      Eigen::Translation3d(100, -50, 2) * Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ());
  w.AddScan(a);
  w.AddScan(b);
  w.Close();
  const E57Data ours = ReadE57(Path("ours.e57"));
  const test::CommandResult r =
      test::RunCommand("node " + support + "/e57_check.mjs " + Path("ours.e57") + " 5000 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["count"].get<size_t>(), ours.cloud.size());
  ASSERT_EQ(j["columns"].get<int>(), 6);  // x y z r g b
  for (size_t i = 0; i < ours.cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(j["first"][i][k].get<double>(), ours.cloud.xyz[i][k], 1e-9) << i;
    ASSERT_EQ(j["first"][i][3].get<double>() * 257, ours.cloud.Find("red")->values[i]) << i;
    ASSERT_EQ(j["first"][i][5].get<double>() * 257, ours.cloud.Find("blue")->values[i]) << i;
  }
}

// CloudCompare opens our file, when the installed CloudCompare reads E57 at all: Debian's
// build has no E57 plugin (libE57Format is not packaged), which a reference file written by
// libE57 proves; then the test says so and skips. Absent CloudCompare also skips.
TEST_F(E57Write, CloudCompareOpensOurFile) {
  if (std::system("command -v CloudCompare > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "CloudCompare is not installed";
  }
  auto count_points = [this](const std::string& e57) {
    const fs::path out = dir_ / ("cc_" + fs::path(e57).stem().string());
    fs::create_directories(out);
    fs::copy_file(e57, out / "in.e57");
    const test::CommandResult r =
        test::RunCommand("cd " + out.string() +
                         " && QT_QPA_PLATFORM=offscreen timeout 300 CloudCompare -SILENT "
                         "-NO_TIMESTAMP -O in.e57 -C_EXPORT_FMT ASC -SAVE_CLOUDS 2>&1");
    size_t lines = 0;
    bool any = false;
    for (const auto& e : fs::directory_iterator(out)) {
      if (e.path().extension() != ".asc") continue;
      any = true;
      std::ifstream in(e.path());
      for (std::string l; std::getline(in, l);) lines += !l.empty() && l[0] != '/';
    }
    return std::make_pair(any ? long(lines) : -1L, r.output);
  };
  const auto ref = count_points(Data("bunnyDouble.e57"));
  if (ref.first < 0) {
    GTEST_SKIP() << "this CloudCompare cannot read E57 (no E57 plugin), not even libE57's "
                    "bunny:\n"
                 << ref.second.substr(ref.second.size() > 400 ? ref.second.size() - 400 : 0);
  }
  ASSERT_EQ(ref.first, 30571);
  E57WriteOptions o;
  o.resolution_m = 1e-4;
  E57Writer w(Path("cc.e57"), o);
  w.AddScan(MakeScan(4000, 10, true));
  w.Close();
  const auto ours = count_points(Path("cc.e57"));
  EXPECT_EQ(ours.first, 4000) << ours.second;
}

TEST(E57Bits, PackAndUnpackAnyWidth) {
  std::mt19937_64 rng(3);
  for (int bits : {1, 3, 7, 8, 13, 31, 32, 33, 57, 63, 64}) {
    e57::BitWriter w;
    std::vector<uint64_t> v;
    for (int i = 0; i < 301; ++i) {
      v.push_back(bits == 64 ? rng() : rng() & ((uint64_t(1) << bits) - 1));
      w.Put(v.back(), bits);
    }
    const std::string s = w.Take();
    EXPECT_EQ(s.size(), (301 * size_t(bits) + 7) / 8);
    e57::BitReader r;
    // Fed in uneven slices, as packets arrive.
    for (size_t at = 0; at < s.size(); at += 5) {
      r.Append(reinterpret_cast<const uint8_t*>(s.data()) + at, std::min<size_t>(5, s.size() - at));
    }
    ASSERT_GE(r.Available(bits), 301u);
    for (int i = 0; i < 301; ++i) ASSERT_EQ(r.Take(bits), v[size_t(i)]) << bits << " " << i;
  }
  EXPECT_EQ(e57::BitsForRange(0, 255), 8);
  EXPECT_EQ(e57::BitsForRange(-2147483648LL, 2147483647LL), 32);
  EXPECT_EQ(e57::BitsForRange(5, 5), 0);
  EXPECT_EQ(e57::BitsForRange(0, 1), 1);
}

}  // namespace
}  // namespace hm::formats
