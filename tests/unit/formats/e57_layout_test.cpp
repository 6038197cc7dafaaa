// E57 features no real file of tests/data/e57 exercises, on files assembled here byte by byte
// from the standard's layout (pages + CRC, header, a CompressedVector section, XML): spherical
// coordinates, Integer coordinates, the invalid-state fields, intensity limits, row/column
// indices, bytestreams cut at different records in each packet, index and empty packets
// skipped, images2D ignored with a note.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "formats/e57.h"
#include "formats/e57_internal.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

namespace fs = std::filesystem;

std::string Le(uint64_t v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s.push_back(char(uint8_t(v >> (8 * i))));
  return s;
}

std::string Packet(uint8_t type, const std::vector<std::string>& streams) {
  std::string body;
  if (type == 1) {
    body = Le(streams.size(), 2);
    for (const auto& s : streams) body += Le(s.size(), 2);
    for (const auto& s : streams) body += s;
  } else {
    body = std::string(type == 0 ? 12 : 8, '\0');  // index: entry count 0, level, reserved
  }
  std::string p = std::string(1, char(type)) + std::string(1, '\0');
  const size_t length = (4 + body.size() + 3) / 4 * 4;
  p += Le(length - 1, 2) + body;
  p.resize(length, '\0');
  return p;
}

// The whole file: header, one section at logical 48 holding `packets`, then the XML with
// "@OFFSET@" replaced by the section's physical offset.
std::string BuildFile(std::string xml, const std::vector<std::string>& packets) {
  std::string body;
  for (const auto& p : packets) body += p;
  std::string logical(48, '\0');
  logical += std::string(1, '\1') + std::string(7, '\0') + Le(32 + body.size(), 8) +
             Le(e57::PhysicalFromLogical(48 + 32), 8) + Le(0, 8) + body;
  xml.replace(xml.find("@OFFSET@"), 8, std::to_string(e57::PhysicalFromLogical(48)));
  const uint64_t xml_at = logical.size();
  logical += xml;
  const uint64_t pages = (logical.size() + 1019) / 1020;
  const std::string header = "ASTM-E57" + Le(1, 4) + Le(0, 4) + Le(pages * 1024, 8) +
                             Le(e57::PhysicalFromLogical(xml_at), 8) + Le(xml.size(), 8) +
                             Le(1024, 8);
  logical.replace(0, 48, header);
  logical.resize(pages * 1020, '\0');
  std::string file;
  for (uint64_t p = 0; p < pages; ++p) {
    const std::string page = logical.substr(p * 1020, 1020);
    const uint32_t crc = e57::Crc32c(reinterpret_cast<const uint8_t*>(page.data()), 1020);
    file += page;
    for (int i = 3; i >= 0; --i) file.push_back(char(uint8_t(crc >> (8 * i))));
  }
  return file;
}

std::string Save(const std::string& name, const std::string& bytes) {
  const std::string p =
      (fs::temp_directory_path() / ("hm_e57_layout_" + std::to_string(::getpid()) + name)).string();
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return p;
}

const char kSphericalXml[] = R"(<?xml version="1.0" encoding="UTF-8"?>
<e57Root type="Structure" xmlns="http://www.astm.org/COMMIT/E57/2010-e57-v1.0">
  <guid type="String"><![CDATA[layout]]></guid>
  <data3D type="Vector" allowHeterogeneousChildren="1">
    <vectorChild type="Structure">
      <guid type="String"><![CDATA[s0]]></guid>
      <pose type="Structure">
        <rotation type="Structure"><w type="Float">0.70710678118654757</w><x type="Float"/>
          <y type="Float"/><z type="Float">0.70710678118654757</z></rotation>
        <translation type="Structure"><x type="Float">100</x><y type="Float">-5</y>
          <z type="Float">2</z></translation>
      </pose>
      <intensityLimits type="Structure"><intensityMinimum type="Integer">0</intensityMinimum>
        <intensityMaximum type="Integer">4095</intensityMaximum></intensityLimits>
      <points type="CompressedVector" fileOffset="@OFFSET@" recordCount="1000">
        <prototype type="Structure">
          <sphericalRange type="ScaledInteger" minimum="0" maximum="100000" scale="0.001"/>
          <sphericalAzimuth type="Float" precision="single"/>
          <sphericalElevation type="Float"/>
          <sphericalInvalidState type="Integer" minimum="0" maximum="2"/>
          <intensity type="Integer" minimum="0" maximum="4095"/>
          <isIntensityInvalid type="Integer" minimum="0" maximum="1"/>
          <rowIndex type="Integer" minimum="0" maximum="9"/>
          <columnIndex type="Integer" minimum="0" maximum="99"/>
        </prototype>
        <codecs type="Vector" allowHeterogeneousChildren="1"/>
      </points>
    </vectorChild>
  </data3D>
  <images2D type="Vector" allowHeterogeneousChildren="1">
    <vectorChild type="Structure"/><vectorChild type="Structure"/>
  </images2D>
</e57Root>
)";

TEST(E57Layout, SphericalInvalidStatesLimitsRowColumnAcrossPackets) {
  const int n = 1000;
  std::vector<e57::BitWriter> w(8);
  std::string az, el;
  for (int i = 0; i < n; ++i) {
    w[0].Put(uint64_t(1000 + 37 * i), 17);  // range (1 + 0.037 i) m
    const float a = float(0.006 * i);
    const double e = -0.5 + 0.001 * i;
    char b[8];
    std::memcpy(b, &a, 4);
    az.append(b, 4);
    std::memcpy(b, &e, 8);
    el.append(b, 8);
    w[3].Put(uint64_t(i % 7 == 0 ? 2 : i % 11 == 0 ? 1 : 0), 2);
    w[4].Put(uint64_t((i * 13) % 4096), 12);
    w[5].Put(uint64_t(i % 5 == 0), 1);
    w[6].Put(uint64_t(i % 10), 4);
    w[7].Put(uint64_t(i / 10), 7);
  }
  std::vector<std::string> streams(8);
  for (int f = 0; f < 8; ++f) streams[size_t(f)] = w[size_t(f)].Take();
  streams[1] = az;
  streams[2] = el;
  // Cut every stream at a different share, so values and records straddle the packets.
  std::vector<std::string> first(8), second(8);
  for (size_t f = 0; f < 8; ++f) {
    const size_t cut = streams[f].size() * (3 + f) / 13;
    first[f] = streams[f].substr(0, cut);
    second[f] = streams[f].substr(cut);
  }
  const std::string path = Save(
      "sph.e57", BuildFile(kSphericalXml,
                           {Packet(1, first), Packet(0, {}), Packet(2, {}), Packet(1, second)}));
  const E57Data d = ReadE57(path);
  fs::remove(path);
  ASSERT_EQ(d.scans.size(), 1u);
  EXPECT_TRUE(d.scans[0].spherical);
  EXPECT_EQ(d.images2d, 2u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_NE(d.notes[0].find("2 images2D ignored"), std::string::npos);
  const Eigen::Isometry3d pose =
      Eigen::Translation3d(100, -5, 2) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  size_t k = 0;
  for (int i = 0; i < n; ++i) {
    if (i % 7 == 0 || i % 11 == 0) continue;  // sphericalInvalidState 2 and 1 are dropped
    ASSERT_LT(k, d.cloud.size());
    const double r = 0.001 * (1000 + 37 * i), a = double(float(0.006 * i)), e = -0.5 + 0.001 * i;
    const Eigen::Vector3d local(r * std::cos(e) * std::cos(a), r * std::cos(e) * std::sin(a),
                                r * std::sin(e));
    ASSERT_LT((d.cloud.xyz[k] - pose * local).norm(), 1e-9) << i;
    const double in = i % 5 == 0 ? 0.0 : double((i * 13) % 4096) / 4095.0;
    ASSERT_NEAR(d.cloud.Find("intensity")->values[k], in, 1e-7) << i;
    ASSERT_EQ(d.cloud.Find("row_index")->values[k], i % 10);
    ASSERT_EQ(d.cloud.Find("column_index")->values[k], i / 10);
    ++k;
  }
  EXPECT_EQ(k, d.cloud.size());
  EXPECT_EQ(d.scans[0].record_count, 1000u);
}

TEST(E57Layout, IntegerCoordinatesAndCartesianInvalidState) {
  std::string xml = kSphericalXml;
  const size_t a = xml.find("<sphericalRange"), b = xml.find("</prototype>");
  xml.replace(a, b - a, R"(<cartesianX type="Integer" minimum="-1000" maximum="1000"/>
          <cartesianY type="Integer" minimum="5" maximum="5"/>
          <cartesianZ type="Integer" minimum="0" maximum="3"/>
          <cartesianInvalidState type="Integer" minimum="0" maximum="2"/>
          )");
  xml.replace(xml.find("recordCount=\"1000\""), 18, "recordCount=\"50\"");
  e57::BitWriter x, z, s;
  for (int i = 0; i < 50; ++i) {
    x.Put(uint64_t(i * 40), 11);  // -1000 + 40 i
    z.Put(uint64_t(i % 4), 2);
    s.Put(uint64_t(i == 3 ? 2 : 0), 2);
  }
  // cartesianY has minimum = maximum: zero bits, an empty bytestream.
  const std::string path =
      Save("int.e57", BuildFile(xml, {Packet(1, {x.Take(), "", z.Take(), s.Take()})}));
  const E57Data d = ReadE57(path);
  fs::remove(path);
  ASSERT_EQ(d.cloud.size(), 49u);
  const Eigen::Isometry3d pose =
      Eigen::Translation3d(100, -5, 2) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  EXPECT_LT((d.cloud.xyz[3] - pose * Eigen::Vector3d(-1000 + 160, 5, 0)).norm(), 1e-9);
  EXPECT_LT((d.cloud.xyz[48] - pose * Eigen::Vector3d(-1000 + 1960, 5, 1)).norm(), 1e-9);
  // A packet whose bytestream count differs from the prototype is an error naming it.
  const std::string bad = Save("bad.e57", BuildFile(xml, {Packet(1, {"", ""})}));
  try {
    ReadE57(bad);
    ADD_FAILURE() << "accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("2 bytestreams, the prototype has 4 fields"),
              std::string::npos)
        << e.what();
  }
  fs::remove(bad);
}

// Every field constant (0 bits): nothing in the file bounds the record count, so a tiny file
// could declare 10^15 identical points (found by reading the reader before fuzzing it). One
// record is fine; more are refused naming the scan, before anything is allocated.
TEST(E57Layout, EveryFieldConstantIsRefusedBeyondOneRecord) {
  std::string xml = kSphericalXml;
  const size_t a = xml.find("<sphericalRange"), b = xml.find("</prototype>");
  xml.replace(a, b - a, R"(<cartesianX type="Integer" minimum="7" maximum="7"/>
          <cartesianY type="Integer" minimum="5" maximum="5"/>
          <cartesianZ type="Integer" minimum="0" maximum="0"/>
          )");
  const size_t rc = xml.find("recordCount=\"1000\"");
  std::string one = xml;
  one.replace(rc, 18, "recordCount=\"1\"");
  const std::string ok = Save("const1.e57", BuildFile(one, {Packet(1, {"", "", ""})}));
  const E57Data d = ReadE57(ok);
  fs::remove(ok);
  ASSERT_EQ(d.cloud.size(), 1u);
  std::string many = xml;
  many.replace(rc, 18, "recordCount=\"1000000000000000\"");
  const std::string bad = Save("constN.e57", BuildFile(many, {Packet(1, {"", "", ""})}));
  try {
    ReadE57(bad);
    ADD_FAILURE() << "accepted";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_NE(std::string(e.what()).find("data3D[0]: recordCount 1000000000000000 but every "
                                         "prototype field is constant"),
              std::string::npos)
        << e.what();
  }
  fs::remove(bad);
  // Our writer never writes such a scan: identical points without other fields read back.
  const std::string same =
      (fs::temp_directory_path() / ("hm_e57_layout_" + std::to_string(::getpid()) + "same.e57"))
          .string();
  E57WriteOptions o;
  o.resolution_m = 1e-3;
  E57Writer w(same, o);
  E57ScanData scan;
  scan.xyz.assign(5, Eigen::Vector3d(1, 2, 3));
  w.AddScan(scan);
  w.Close();
  const E57Data r = ReadE57(same);
  fs::remove(same);
  ASSERT_EQ(r.cloud.size(), 5u);
  EXPECT_LT((r.cloud.xyz[4] - Eigen::Vector3d(1, 2, 3)).norm(), 1e-9);
}

}  // namespace
}  // namespace hm::formats
