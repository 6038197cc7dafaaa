// Broken sessions: each case breaks one thing in a valid fixture and asserts exit 1, a message
// naming the problem (file and what), and that nothing was written into the session.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "formats/e57.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

struct BrokenCase {
  std::string name;
  std::function<void(const std::string& s)> breakit;
  std::vector<std::string> needles;  // all must appear in the output
};

void Replace(const std::string& s, const std::string& rel, const std::string& from,
             const std::string& to) {
  test::ReplaceInFile(s + "/" + rel, from, to);
}

// Rewrites line `line` (1-based) of a text file.
void SetLine(const std::string& path, int line, const std::string& text) {
  std::istringstream in(test::ReadText(path));
  std::string out, l;
  for (int i = 1; std::getline(in, l); ++i) out += (i == line ? text : l) + "\n";
  test::WriteText(path, out);
}

std::vector<BrokenCase> Cases() {
  return {
      {"MissingSessionYaml",
       [](const std::string& s) { fs::remove(s + "/session.yaml"); },
       {"session.yaml", "missing file"}},
      {"YamlSyntaxError",
       [](const std::string& s) { test::WriteText(s + "/session.yaml", "a: [1,\n"); },
       {"session.yaml", "YAML syntax error"}},
      {"UnknownVersion",
       [](const std::string& s) {
         Replace(s, "session.yaml", "format_version: 1", "format_version: 7");
       },
       {"session.yaml", "unknown version 7"}},
      {"MissingRequiredKey",
       [](const std::string& s) { Replace(s, "session.yaml", "acc_unit: g", "acc_unt: g"); },
       {"rig.imu.acc_unit: missing"}},
      {"MissingFramesCsv",
       [](const std::string& s) { fs::remove(s + "/lidar/frames.csv"); },
       {"lidar/frames.csv", "missing file"}},
      {"BadFramesHeader",
       [](const std::string& s) {
         Replace(s, "lidar/frames.csv", "id,stamp,file", "id,time,file");
       },
       {"lidar/frames.csv:1", "bad header"}},
      {"NaNInImu",
       [](const std::string& s) { SetLine(s + "/imu.csv", 5, "99.915,0,0,0,nan,0,1"); },
       {"imu.csv:5", "NaN"}},
      {"NonMonotonicFrameStamps",
       [](const std::string& s) {
         Replace(s, "lidar/frames.csv", "5,100.500000000", "5,100.350000000");
       },
       {"lidar/frames.csv:7", "non-monotonic"}},
      {"NonMonotonicImuStamps",
       [](const std::string& s) { SetLine(s + "/imu.csv", 10, "99.9,0,0,0,0,0,1"); },
       {"imu.csv:10", "non-monotonic"}},
      {"TruncatedPcd",
       [](const std::string& s) {
         std::string p = s + "/lidar/frames/000003.pcd";
         std::string b = test::ReadText(p);
         test::WriteText(p, b.substr(0, b.size() - 100));
       },
       {"lidar/frames/000003.pcd", "truncated"}},
      {"MissingFrameFile",
       [](const std::string& s) { fs::remove(s + "/lidar/frames/000004.pcd"); },
       {"lidar/frames.csv:6", "missing file 'lidar/frames/000004.pcd'"}},
      {"PathEscapeDotDot",
       [](const std::string& s) {
         Replace(s, "lidar/frames.csv", "000002.pcd", "../../../etc/passwd");
       },
       {"lidar/frames.csv:4", "leaves the session folder"}},
      {"AbsolutePath",
       [](const std::string& s) { Replace(s, "camera/images.csv", "img0.png", "/etc/hostname"); },
       {"camera/images.csv:2", "absolute path"}},
      {"SymlinkOutOfSession",
       [](const std::string& s) {
         fs::remove(s + "/lidar/frames/000001.pcd");
         fs::create_symlink("/etc/hostname", s + "/lidar/frames/000001.pcd");
       },
       {"lidar/frames.csv:3", "outside the session folder"}},
      {"EmptyFrame",
       [](const std::string& s) {
         formats::PointCloud c;
         c.AddField("intensity", formats::ScalarType::kFloat32);
         c.AddField("t", formats::ScalarType::kFloat32);
         formats::WritePcd(s + "/lidar/frames/000007.pcd", c);
       },
       {"lidar/frames/000007.pcd", "empty frame"}},
      {"PcdWithoutTimeField",
       [](const std::string& s) {
         formats::PointCloud c = formats::ReadPcd(s + "/lidar/frames/000008.pcd");
         c.fields.pop_back();
         formats::WritePcd(s + "/lidar/frames/000008.pcd", c);
       },
       {"lidar/frames/000008.pcd", "missing field 't'"}},
      {"NaNPoint",
       [](const std::string& s) {
         formats::PointCloud c = formats::ReadPcd(s + "/lidar/frames/000009.pcd");
         c.xyz[5].x() = std::nan("");
         formats::WritePcd(s + "/lidar/frames/000009.pcd", c);
       },
       {"lidar/frames/000009.pcd", "NaN"}},
      {"ImuInWrongUnit",
       [](const std::string& s) { Replace(s, "session.yaml", "acc_unit: g", "acc_unit: m/s2"); },
       {"imu.csv", "look like g but rig.imu.acc_unit says m/s2"}},
      {"PointTimeOutOfRange",
       [](const std::string& s) {
         formats::PointCloud c = formats::ReadPcd(s + "/lidar/frames/000010.pcd");
         c.Find("t")->values[3] = 2.5;  // ms written as s, say
         formats::WritePcd(s + "/lidar/frames/000010.pcd", c);
       },
       {"lidar/frames/000010.pcd", "per-point t"}},
      {"ScanEndBeforeStart",
       [](const std::string& s) {
         Replace(s, "stations/S01/scans.csv", "200.000000000,202.000000000",
                 "203.000000000,202.000000000");
       },
       {"stations/S01/scans.csv:2", "stamp_end must be after stamp_start"}},
      {"ImageWrongSize",
       [](const std::string& s) { Replace(s, "session.yaml", "rows: 48", "rows: 50"); },
       {"camera/images.csv:2", "is 48x64"}},
      {"CalibrationStationUnknown",
       [](const std::string& s) { Replace(s, "session.yaml", "station: S01", "station: S09"); },
       {"calibration: station 'S09'"}},
      {"DuplicateFrameId",
       [](const std::string& s) { Replace(s, "lidar/frames.csv", "\n3,", "\n2,"); },
       {"lidar/frames.csv:5", "duplicate frame id 2"}},
      // Integer cells are never truncated: not "3.7", "1e20", nor one beyond the type.
      {"FractionalFrameId",
       [](const std::string& s) { Replace(s, "lidar/frames.csv", "\n3,", "\n3.7,"); },
       {"lidar/frames.csv:5", "id: not an integer '3.7'"}},
      {"ExponentFrameId",
       [](const std::string& s) { Replace(s, "lidar/frames.csv", "\n3,", "\n1e20,"); },
       {"lidar/frames.csv:5", "id: not an integer '1e20'"}},
      {"StateBeyondInt",
       [](const std::string& s) {
         Replace(s, "stations/S01/scans.csv", "\n1,45,", "\n4294967297,45,");
       },
       {"stations/S01/scans.csv:3", "state: integer '4294967297' out of range"}},
      // The OS would open "000002.pcd" for "000002.pcd\0x": a file the cell does not name.
      {"NulInFramePath",
       [](const std::string& s) {
         Replace(s, "lidar/frames.csv", "000002.pcd", std::string("000002.pcd\0x", 12));
       },
       {"lidar/frames.csv:4", "file name contains a NUL byte"}},
      {"TlsUnknownFormat",
       [](const std::string& s) { Replace(s, "tls/tls.yaml", "format: ply", "format: xyz"); },
       {"tls/tls.yaml", "unknown format 'xyz'"}},
      {"TlsBrokenE57",
       [](const std::string& s) {
         // A valid E57 of ours with one byte changed: its page's CRC no longer matches.
         formats::E57WriteOptions o;
         o.resolution_m = 1e-4;
         formats::E57ScanData scan;
         scan.xyz = formats::ReadPly(s + "/tls/ref.ply").cloud.xyz;
         formats::E57Writer w(s + "/tls/ref.e57", o);
         w.AddScan(scan);
         w.Close();
         std::string b = test::ReadText(s + "/tls/ref.e57");
         b[2000] = char(b[2000] ^ 0x10);
         test::WriteText(s + "/tls/ref.e57", b);
         Replace(s, "tls/tls.yaml", "format: ply", "format: e57");
         Replace(s, "tls/tls.yaml", "ref.ply", "ref.e57");
       },
       {"tls/ref.e57", "page 1 (bytes 1024..2047): CRC-32C mismatch"}},
      {"TlsTruncatedPly",
       [](const std::string& s) {
         const std::string b = test::ReadText(s + "/tls/ref.ply");
         test::WriteText(s + "/tls/ref.ply", b.substr(0, b.size() - 100));
       },
       {"tls/ref.ply"}},
      {"ImuGap",
       [](const std::string& s) {
         std::istringstream in(test::ReadText(s + "/imu.csv"));
         std::string out, l;
         for (int i = 1; std::getline(in, l); ++i)
           if (i < 100 || i > 130) out += l + "\n";
         test::WriteText(s + "/imu.csv", out);
       },
       {"imu.csv:100", "gap of"}},
  };
}

void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.name; }

class BrokenSession : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenSession, FailsClearlyAndWritesNothingIntoTheSession) {
  const BrokenCase& c = GetParam();
  test::TempDir d("broken-" + c.name);
  const std::string s = d / "S";
  test::WriteValidSession(s);
  c.breakit(s);
  auto before = test::SnapshotDir(s);
  auto r = test::RunHybridmap("ingest --session " + s + " --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const auto& n : c.needles)
    EXPECT_NE(r.output.find(n), std::string::npos) << "needle '" << n << "' not in:\n" << r.output;
  EXPECT_EQ(test::SnapshotDir(s), before);
  EXPECT_FALSE(fs::exists(d / "W/ingest/manifest.json"));
  EXPECT_TRUE(fs::exists(d / "W/ingest/status.json"));
}

INSTANTIATE_TEST_SUITE_P(Cases, BrokenSession, ::testing::ValuesIn(Cases()),
                         [](const auto& tp) { return tp.param.name; });

TEST(BrokenSessionReport, ListsEveryProblemNotJustTheFirst) {
  test::TempDir d("broken-many");
  const std::string s = d / "S";
  test::WriteValidSession(s);
  fs::remove(s + "/lidar/frames/000004.pcd");
  SetLine(s + "/imu.csv", 5, "99.915,0,0,0,nan,0,1");
  Replace(s, "stations/S01/scans.csv", "200.000000000,202.000000000",
          "203.000000000,202.000000000");
  auto r = test::RunHybridmap("ingest --session " + s + " --work " + (d / "W"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("000004.pcd"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("imu.csv:5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scans.csv:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 problem(s)"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hm
