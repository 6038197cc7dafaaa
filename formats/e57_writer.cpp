// Writing E57 files: per scan a CompressedVector section of bit-packed data packets (cartesian
// ScaledInteger at the resolution, Float intensity and time, Integer colour), then the XML
// section (pugixml) and the header on page 0. Layout: docs/e57-format.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <pugixml.hpp>
#include <random>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/e57.h"
#include "formats/e57_internal.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

// GPS time = Unix time - (1980-01-06 - 1970-01-01) + leap seconds since 1980 (18 since 2017).
constexpr double kGpsMinusUnix = -315964800.0 + 18.0;

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

pugi::xml_node Add(pugi::xml_node parent, const char* name, const char* type) {
  pugi::xml_node n = parent.append_child(name);
  n.append_attribute("type") = type;
  return n;
}
void AddString(pugi::xml_node parent, const char* name, const std::string& v) {
  Add(parent, name, "String").append_child(pugi::node_cdata).set_value(v.c_str());
}
void AddFloat(pugi::xml_node parent, const char* name, double v) {
  Add(parent, name, "Float").text().set(Num(v).c_str());
}
void AddInteger(pugi::xml_node parent, const char* name, int64_t v) {
  Add(parent, name, "Integer").text().set(std::to_string(v).c_str());
}
void AddDateTime(pugi::xml_node parent, const char* name, double gps) {
  pugi::xml_node t = Add(parent, name, "Structure");
  AddFloat(t, "dateTimeValue", gps);
  AddInteger(t, "isAtomicClockReferenced", 0);
}

}  // namespace

// What the XML says of a scan already written.
struct E57Writer::State {
  struct Scan {
    E57ScanData meta;  // without the point arrays
    uint64_t offset = 0, count = 0;
    int64_t min[3] = {0, 0, 0}, max[3] = {0, 0, 0};
    bool intensity = false, rgb = false, time = false;
    double t0 = 0.0, t_max = 0.0;
  };
  AtomicFile file;
  e57::PagedWriter pages;
  std::vector<Scan> scans;
  bool closed = false;
  explicit State(const std::string& path) : file(path), pages(&file) {}
};

std::string GuidFromBits(uint64_t a, uint64_t b) {
  char s[48];
  std::snprintf(s, sizeof s, "{%08x-%04x-4%03x-%04x-%012llx}", unsigned(a >> 32),
                unsigned((a >> 16) & 0xFFFF), unsigned(a & 0xFFF),
                unsigned(0x8000 | ((b >> 48) & 0x3FFF)),
                static_cast<unsigned long long>(b & 0xFFFFFFFFFFFFull));
  return s;
}

std::string RandomGuid() {
  std::random_device rd;
  std::mt19937_64 g((uint64_t(rd()) << 32) ^ rd());
  const uint64_t a = g();
  return GuidFromBits(a, g());
}

double GpsTimeFromUnix(double unix_s) { return unix_s + kGpsMinusUnix; }

E57Writer::E57Writer(const std::string& path, E57WriteOptions options)
    : path_(path), options_(std::move(options)) {
  if (!(options_.resolution_m > 0.0) || !std::isfinite(options_.resolution_m)) {
    throw FormatError(path_, 0, "E57 writer: resolution_m must be > 0");
  }
  state_ = std::make_unique<State>(path_);
  state_->pages.Append(std::string(e57::kFileHeaderSize, '\0'));  // patched by Close
}

E57Writer::~E57Writer() = default;

void E57Writer::AddScan(const E57ScanData& scan) {
  const std::string where = "scan " + std::to_string(state_->scans.size());
  const size_t n = scan.xyz.size();
  if ((!scan.intensity.empty() && scan.intensity.size() != n) ||
      (!scan.rgb.empty() && scan.rgb.size() != n) ||
      (!scan.time.empty() && scan.time.size() != n)) {
    throw FormatError(path_, 0, where + ": intensity/rgb/time sizes differ from xyz");
  }
  const Eigen::Matrix3d R = scan.file_from_scan.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 || R.determinant() < 0) {
    throw FormatError(path_, 0, where + ": the pose is not a rotation");
  }
  State::Scan s;
  // The scan's strings and pose only (not a copy of its point arrays).
  s.meta.guid = scan.guid;
  s.meta.name = scan.name;
  s.meta.description = scan.description;
  s.meta.sensor_vendor = scan.sensor_vendor;
  s.meta.sensor_model = scan.sensor_model;
  s.meta.sensor_serial = scan.sensor_serial;
  s.meta.sensor_software = scan.sensor_software;
  s.meta.file_from_scan = scan.file_from_scan;
  s.count = n;
  s.intensity = !scan.intensity.empty();
  s.rgb = !scan.rgb.empty();
  s.time = !scan.time.empty();
  // Quantize; the bounds give each axis' bit count.
  std::vector<int64_t> raw(3 * n);
  const double res = options_.resolution_m;
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double q = std::round(scan.xyz[i][k] / res);
      if (!std::isfinite(q) || std::abs(q) > 9.0e18) {
        throw FormatError(path_, 0,
                          where + ", point " + std::to_string(i) +
                              ": coordinate not finite or too large for the resolution");
      }
      raw[3 * i + k] = int64_t(q);
      if (i == 0 || raw[3 * i + k] < s.min[k]) s.min[k] = raw[3 * i + k];
      if (i == 0 || raw[3 * i + k] > s.max[k]) s.max[k] = raw[3 * i + k];
    }
  }
  if (s.time) {
    s.t0 = *std::min_element(scan.time.begin(), scan.time.end());
    s.t_max = *std::max_element(scan.time.begin(), scan.time.end()) - s.t0;
  }
  int bits[3];
  int record_bits = 0;
  for (int k = 0; k < 3; ++k) record_bits += bits[k] = e57::BitsForRange(s.min[k], s.max[k]);
  if (record_bits == 0 && n > 1) {
    // Identical points and no other field: readers (ours) refuse a record count no data
    // confirms, so x gets a range of two values (1 bit a point, all 0).
    s.max[0] = s.min[0] + 1;
    record_bits = bits[0] = e57::BitsForRange(s.min[0], s.max[0]);
  }
  const size_t nf = 3 + (s.intensity ? 1 : 0) + (s.rgb ? 3 : 0) + (s.time ? 1 : 0);
  record_bits += (s.intensity ? 32 : 0) + (s.rgb ? 24 : 0) + (s.time ? 64 : 0);
  // Records per packet: a multiple of 64, so that every bytestream holds whole bytes of whole
  // records (packets split the streams at the same record, as readers handle best).
  const uint64_t header = 6 + 2 * nf, room = (e57::kMaxPacket - header - 3) * 8;
  const uint64_t per_packet = record_bits == 0
                                  ? std::max<uint64_t>(n, 1)
                                  : std::max<uint64_t>(64, room / record_bits / 64 * 64);
  std::string body;
  body.reserve(n / 8 * uint64_t(record_bits) + (n / per_packet + 1) * (header + 8 * nf));
  std::vector<e57::BitWriter> bw(nf);
  std::vector<std::string> buf(nf);
  for (uint64_t first = 0; first < n || (n == 0 && first == 0); first += per_packet) {
    const uint64_t last = std::min<uint64_t>(n, first + per_packet);
    for (int k = 0; k < 3; ++k) {
      for (uint64_t i = first; i < last; ++i)
        bw[k].Put(uint64_t(raw[3 * i + k] - s.min[k]), bits[k]);
      buf[k] = bw[k].Take();
    }
    size_t f = 3;
    if (s.intensity) {
      buf[f].clear();
      for (uint64_t i = first; i < last; ++i) {
        uint32_t u;
        std::memcpy(&u, &scan.intensity[i], 4);
        e57::StoreLe<uint32_t>(&buf[f], u);
      }
      ++f;
    }
    if (s.rgb) {
      for (int c = 0; c < 3; ++c, ++f) {
        buf[f].clear();
        for (uint64_t i = first; i < last; ++i) buf[f].push_back(char(scan.rgb[i][c]));
      }
    }
    if (s.time) {
      buf[f].clear();
      for (uint64_t i = first; i < last; ++i) {
        const double t = scan.time[i] - s.t0;
        uint64_t u;
        std::memcpy(&u, &t, 8);
        e57::StoreLe<uint64_t>(&buf[f], u);
      }
    }
    size_t length = header;
    for (const auto& b : buf) length += b.size();
    const size_t padded = (length + 3) / 4 * 4;
    body.push_back(char(1));  // data packet
    body.push_back(char(0));  // flags
    e57::StoreLe<uint16_t>(&body, uint16_t(padded - 1));
    e57::StoreLe<uint16_t>(&body, uint16_t(nf));
    for (const auto& b : buf) e57::StoreLe<uint16_t>(&body, uint16_t(b.size()));
    for (const auto& b : buf) body += b;
    body.append(padded - length, '\0');
    if (n == 0) break;
  }
  std::string section;
  section.push_back(char(1));  // CompressedVector
  section.append(7, '\0');
  const uint64_t start = state_->pages.logical_position();
  e57::StoreLe<uint64_t>(&section, e57::kSectionHeaderSize + body.size());
  e57::StoreLe<uint64_t>(&section, e57::PhysicalFromLogical(start + e57::kSectionHeaderSize));
  e57::StoreLe<uint64_t>(&section, 0);  // no index packet
  s.offset = e57::PhysicalFromLogical(start);
  state_->pages.Append(section);
  state_->pages.Append(body);
  state_->scans.push_back(std::move(s));
}

uint64_t E57Writer::Close() {
  State& st = *state_;
  if (st.closed) throw FormatError(path_, 0, "E57 writer: Close called twice");
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("e57Root");
  root.append_attribute("type") = "Structure";
  root.append_attribute("xmlns") = "http://www.astm.org/COMMIT/E57/2010-e57-v1.0";
  AddString(root, "formatName", "ASTM E57 3D Imaging Data File");
  AddString(root, "guid", options_.guid.empty() ? RandomGuid() : options_.guid);
  AddInteger(root, "versionMajor", 1);
  AddInteger(root, "versionMinor", 0);
  AddString(root, "e57LibraryVersion", options_.library_version);
  if (!options_.coordinate_metadata.empty()) {
    AddString(root, "coordinateMetadata", options_.coordinate_metadata);
  }
  const double now = GpsTimeFromUnix(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  AddDateTime(root, "creationDateTime", options_.creation_gps_time.value_or(now));
  pugi::xml_node data3d = Add(root, "data3D", "Vector");
  data3d.append_attribute("allowHeterogeneousChildren") = "1";
  const double res = options_.resolution_m;
  for (const State::Scan& s : st.scans) {
    pugi::xml_node v = Add(data3d, "vectorChild", "Structure");
    AddString(v, "guid", s.meta.guid.empty() ? RandomGuid() : s.meta.guid);
    if (!s.meta.name.empty()) AddString(v, "name", s.meta.name);
    if (!s.meta.description.empty()) AddString(v, "description", s.meta.description);
    if (!s.meta.sensor_vendor.empty()) AddString(v, "sensorVendor", s.meta.sensor_vendor);
    if (!s.meta.sensor_model.empty()) AddString(v, "sensorModel", s.meta.sensor_model);
    if (!s.meta.sensor_serial.empty()) AddString(v, "sensorSerialNumber", s.meta.sensor_serial);
    if (!s.meta.sensor_software.empty()) {
      AddString(v, "sensorSoftwareVersion", s.meta.sensor_software);
    }
    pugi::xml_node pose = Add(v, "pose", "Structure");
    const Eigen::Quaterniond q(s.meta.file_from_scan.linear());
    pugi::xml_node rot = Add(pose, "rotation", "Structure");
    AddFloat(rot, "w", q.w());
    AddFloat(rot, "x", q.x());
    AddFloat(rot, "y", q.y());
    AddFloat(rot, "z", q.z());
    pugi::xml_node tr = Add(pose, "translation", "Structure");
    const Eigen::Vector3d t = s.meta.file_from_scan.translation();
    AddFloat(tr, "x", t.x());
    AddFloat(tr, "y", t.y());
    AddFloat(tr, "z", t.z());
    if (s.count > 0) {
      pugi::xml_node b = Add(v, "cartesianBounds", "Structure");
      const char* names[3][2] = {
          {"xMinimum", "xMaximum"}, {"yMinimum", "yMaximum"}, {"zMinimum", "zMaximum"}};
      for (int k = 0; k < 3; ++k) {
        AddFloat(b, names[k][0], double(s.min[k]) * res);
        AddFloat(b, names[k][1], double(s.max[k]) * res);
      }
    }
    if (s.intensity) {
      pugi::xml_node l = Add(v, "intensityLimits", "Structure");
      AddFloat(l, "intensityMinimum", 0.0);
      AddFloat(l, "intensityMaximum", 1.0);
    }
    if (s.rgb) {
      pugi::xml_node l = Add(v, "colorLimits", "Structure");
      for (const char* c : {"Red", "Green", "Blue"}) {
        AddInteger(l, ("color" + std::string(c) + "Minimum").c_str(), 0);
        AddInteger(l, ("color" + std::string(c) + "Maximum").c_str(), 255);
      }
    }
    if (s.time) AddDateTime(v, "acquisitionStart", s.t0);
    pugi::xml_node pts = Add(v, "points", "CompressedVector");
    pts.append_attribute("fileOffset") = std::to_string(s.offset).c_str();
    pts.append_attribute("recordCount") = std::to_string(s.count).c_str();
    pugi::xml_node proto = Add(pts, "prototype", "Structure");
    for (int k = 0; k < 3; ++k) {
      pugi::xml_node c = Add(proto,
                             k == 0   ? "cartesianX"
                             : k == 1 ? "cartesianY"
                                      : "cartesianZ",
                             "ScaledInteger");
      c.append_attribute("minimum") = std::to_string(s.min[k]).c_str();
      c.append_attribute("maximum") = std::to_string(s.max[k]).c_str();
      c.append_attribute("scale") = Num(res).c_str();
      c.append_attribute("offset") = "0";
    }
    if (s.intensity) {
      pugi::xml_node c = Add(proto, "intensity", "Float");
      c.append_attribute("precision") = "single";
    }
    if (s.rgb) {
      for (const char* name : {"colorRed", "colorGreen", "colorBlue"}) {
        pugi::xml_node c = Add(proto, name, "Integer");
        c.append_attribute("minimum") = "0";
        c.append_attribute("maximum") = "255";
      }
    }
    if (s.time) {
      pugi::xml_node c = Add(proto, "timeStamp", "Float");
      c.append_attribute("minimum") = "0";
      c.append_attribute("maximum") = Num(s.t_max).c_str();
    }
    Add(pts, "codecs", "Vector").append_attribute("allowHeterogeneousChildren") = "1";
  }
  Add(root, "images2D", "Vector").append_attribute("allowHeterogeneousChildren") = "1";
  std::ostringstream xml_stream;
  doc.save(xml_stream, "  ", pugi::format_default, pugi::encoding_utf8);
  const std::string xml = xml_stream.str();
  const uint64_t xml_start = st.pages.logical_position();
  const uint64_t end = xml_start + xml.size();
  const uint64_t physical_length = (end + e57::kPageData - 1) / e57::kPageData * e57::kPageSize;
  std::string header = "ASTM-E57";
  e57::StoreLe<uint32_t>(&header, 1);
  e57::StoreLe<uint32_t>(&header, 0);
  e57::StoreLe<uint64_t>(&header, physical_length);
  e57::StoreLe<uint64_t>(&header, e57::PhysicalFromLogical(xml_start));
  e57::StoreLe<uint64_t>(&header, xml.size());
  e57::StoreLe<uint64_t>(&header, e57::kPageSize);
  st.pages.Append(xml);
  const uint64_t written = st.pages.Finish(header);
  st.file.Commit();
  st.closed = true;
  return written;
}

}  // namespace hm::formats
