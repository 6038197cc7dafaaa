// Reading E57 files: header, XML (e57_xml.cpp), and each scan's CompressedVector binary
// section packet by packet (ASTM E2807 section 9), every page's CRC checked on load.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "formats/e57.h"
#include "formats/e57_internal.h"
#include "formats/e57_schema.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

using e57::FieldDesc;
using e57::ScanDesc;

E57Header ReadHeader(e57::PagedReader& r) {
  uint8_t h[e57::kFileHeaderSize];
  r.Read(0, sizeof h, h, "file header");
  if (std::memcmp(h, "ASTM-E57", 8) != 0) {
    throw FormatError(r.path(), 0, "not an E57 file (signature is not ASTM-E57)");
  }
  E57Header e;
  e.version_major = e57::LoadLe<uint32_t>(h + 8);
  e.version_minor = e57::LoadLe<uint32_t>(h + 12);
  e.file_physical_length = e57::LoadLe<uint64_t>(h + 16);
  e.xml_physical_offset = e57::LoadLe<uint64_t>(h + 24);
  e.xml_logical_length = e57::LoadLe<uint64_t>(h + 32);
  e.page_size = e57::LoadLe<uint64_t>(h + 40);
  const std::string& f = r.path();
  if (e.version_major != 1) {
    throw FormatError(f, 0,
                      "header: E57 version " + std::to_string(e.version_major) + "." +
                          std::to_string(e.version_minor) + " (only 1.x is defined)");
  }
  if (e.page_size != e57::kPageSize) {
    throw FormatError(f, 0, "header: pageSize " + std::to_string(e.page_size) + ", expected 1024");
  }
  if (e.file_physical_length != r.physical_size()) {
    throw FormatError(f, 0,
                      "header: filePhysicalLength " + std::to_string(e.file_physical_length) +
                          " but the file has " + std::to_string(r.physical_size()) +
                          " bytes (truncated or appended to)");
  }
  if (!e57::IsDataOffset(e.xml_physical_offset) || e.xml_logical_length == 0 ||
      e57::LogicalFromPhysical(e.xml_physical_offset) + e.xml_logical_length > r.logical_size()) {
    throw FormatError(f, 0,
                      "header: XML section (offset " + std::to_string(e.xml_physical_offset) +
                          ", length " + std::to_string(e.xml_logical_length) +
                          ") is not inside the file");
  }
  return e;
}

struct Section {
  uint64_t begin = 0, end = 0;  // logical
  uint64_t data = 0;            // logical offset of the first packet
};

Section ReadSectionHeader(e57::PagedReader& r, const ScanDesc& d, size_t index) {
  const std::string what = "data3D[" + std::to_string(index) +
                           "].points binary section (XML line " + std::to_string(d.line) +
                           ", fileOffset " + std::to_string(d.file_offset) + ")";
  const std::string& f = r.path();
  if (d.file_offset < e57::kFileHeaderSize || !e57::IsDataOffset(d.file_offset)) {
    throw FormatError(f, 0, what + ": the offset is inside the file header or a checksum");
  }
  Section s;
  s.begin = e57::LogicalFromPhysical(d.file_offset);
  uint8_t h[e57::kSectionHeaderSize];
  r.Read(s.begin, sizeof h, h, what);
  if (h[0] != 1) {
    throw FormatError(
        f, 0, what + ": section id " + std::to_string(h[0]) + ", expected 1 (CompressedVector)");
  }
  const uint64_t length = e57::LoadLe<uint64_t>(h + 8);
  const uint64_t data = e57::LoadLe<uint64_t>(h + 16);
  if (length < e57::kSectionHeaderSize || s.begin + length > r.logical_size()) {
    throw FormatError(
        f, 0, what + ": section length " + std::to_string(length) + " does not fit in the file");
  }
  s.end = s.begin + length;
  if (d.info.record_count > 0) {
    s.data = e57::LogicalFromPhysical(data);
    if (!e57::IsDataOffset(data) || s.data < s.begin + e57::kSectionHeaderSize || s.data >= s.end) {
      throw FormatError(
          f, 0,
          what + ": dataPhysicalOffset " + std::to_string(data) + " is not inside the section");
    }
  }
  return s;
}

// Per-record roles of the prototype's fields (-1 = absent).
struct Roles {
  int xyz[3] = {-1, -1, -1}, sph[3] = {-1, -1, -1}, cart_invalid = -1, sph_invalid = -1;
  int intensity = -1, intensity_invalid = -1, rgb[3] = {-1, -1, -1}, color_invalid = -1;
  int time = -1, time_invalid = -1, row = -1, column = -1;
  explicit Roles(const ScanDesc& d) {
    const std::pair<const char*, int*> names[] = {{"cartesianX", &xyz[0]},
                                                  {"cartesianY", &xyz[1]},
                                                  {"cartesianZ", &xyz[2]},
                                                  {"sphericalRange", &sph[0]},
                                                  {"sphericalAzimuth", &sph[1]},
                                                  {"sphericalElevation", &sph[2]},
                                                  {"cartesianInvalidState", &cart_invalid},
                                                  {"sphericalInvalidState", &sph_invalid},
                                                  {"intensity", &intensity},
                                                  {"isIntensityInvalid", &intensity_invalid},
                                                  {"colorRed", &rgb[0]},
                                                  {"colorGreen", &rgb[1]},
                                                  {"colorBlue", &rgb[2]},
                                                  {"isColorInvalid", &color_invalid},
                                                  {"timeStamp", &time},
                                                  {"isTimeStampInvalid", &time_invalid},
                                                  {"rowIndex", &row},
                                                  {"columnIndex", &column}};
    for (size_t i = 0; i < d.fields.size(); ++i) {
      for (const auto& [n, slot] : names) {
        if (d.fields[i].name == n) *slot = int(i);
      }
    }
  }
};

// Growing columns of every scan's kept points.
struct Columns {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<double> scan, intensity, rgb[3], time, row, column;
};

// Maps a value to 0..1 by [lo, hi]; the raw value when the range is unusable.
double Normalize(double v, const std::optional<std::pair<double, double>>& limits,
                 const FieldDesc& f) {
  const auto [lo, hi] = limits ? *limits : f.ValueRange();
  if (!(hi > lo) || !std::isfinite(hi - lo)) return v;
  return (v - lo) / (hi - lo);
}

double Decode(e57::BitReader& s, const FieldDesc& f) {
  if (f.kind == FieldDesc::Kind::kFloat) {
    const uint8_t* p = s.TakeBytes(f.single ? 4 : 8);
    if (f.single) {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    double v;
    std::memcpy(&v, p, 8);
    return v;
  }
  const uint64_t raw = f.bits == 0 ? 0 : s.Take(f.bits);
  const double v = double(int64_t(uint64_t(f.min) + raw));
  return f.kind == FieldDesc::Kind::kInteger ? v : v * f.scale + f.offset;
}

// Decodes `n` records from the streams and appends the kept points.
void AppendRecords(std::vector<e57::BitReader>& streams, const ScanDesc& d, const Roles& ro,
                   size_t scan_index, uint64_t n, Columns* c, std::vector<double>* rec) {
  const size_t nf = d.fields.size();
  const Eigen::Isometry3d& pose = d.info.file_from_scan;
  for (uint64_t k = 0; k < n; ++k) {
    for (size_t i = 0; i < nf; ++i) (*rec)[i] = Decode(streams[i], d.fields[i]);
    const double* v = rec->data();
    Eigen::Vector3d p;
    if (ro.xyz[0] >= 0) {
      if (ro.cart_invalid >= 0 && v[ro.cart_invalid] != 0) continue;
      p = Eigen::Vector3d(v[ro.xyz[0]], v[ro.xyz[1]], v[ro.xyz[2]]);
    } else {
      if (ro.sph_invalid >= 0 && v[ro.sph_invalid] != 0) continue;
      const double r = v[ro.sph[0]], az = v[ro.sph[1]], el = v[ro.sph[2]];
      p = Eigen::Vector3d(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az),
                          r * std::sin(el));
    }
    c->xyz.push_back(pose * p);
    c->scan.push_back(double(scan_index));
    const bool bad_i = ro.intensity_invalid >= 0 && v[ro.intensity_invalid] != 0;
    c->intensity.push_back(
        ro.intensity < 0 || bad_i
            ? 0.0
            : Normalize(v[ro.intensity], d.intensity_limits, d.fields[size_t(ro.intensity)]));
    const bool bad_c = ro.color_invalid >= 0 && v[ro.color_invalid] != 0;
    for (int j = 0; j < 3; ++j) {
      double x = 0.0;
      if (ro.rgb[j] >= 0 && !bad_c) {
        x = Normalize(v[ro.rgb[j]], d.color_limits[j], d.fields[size_t(ro.rgb[j])]);
        x = std::round(std::clamp(x, 0.0, 1.0) * 65535.0);
      }
      c->rgb[j].push_back(x);
    }
    const bool bad_t = ro.time_invalid >= 0 && v[ro.time_invalid] != 0;
    c->time.push_back(ro.time < 0 || bad_t ? 0.0 : d.acquisition_start + v[ro.time]);
    c->row.push_back(ro.row < 0 ? -1.0 : v[ro.row]);
    c->column.push_back(ro.column < 0 ? -1.0 : v[ro.column]);
  }
}

void ReadPoints(e57::PagedReader& r, const ScanDesc& d, const Section& s, size_t index,
                Columns* c) {
  const std::string& f = r.path();
  const std::string scan = "data3D[" + std::to_string(index) + "]";
  const Roles ro(d);
  const size_t nf = d.fields.size();
  std::vector<e57::BitReader> streams(nf);
  std::vector<double> rec(nf);
  std::vector<uint8_t> packet;
  uint64_t pos = s.data, done = 0;
  const uint64_t count = d.info.record_count;
  // Values of 0 bits (an Integer with minimum = maximum) take no bytes: with every field so,
  // nothing in the file bounds the records, and a small file could declare 10^15 of them.
  const bool all_constant = std::all_of(d.fields.begin(), d.fields.end(),
                                        [](const e57::FieldDesc& fd) { return fd.bits == 0; });
  if (all_constant && count > 1) {
    throw FormatError(f, 0,
                      scan + ": recordCount " + std::to_string(count) +
                          " but every prototype field is constant (minimum = maximum, 0 bits): "
                          "the data cannot hold or confirm more than one record");
  }
  while (done < count) {
    const std::string at = scan + ": packet at logical offset " + std::to_string(pos);
    if (pos + 4 > s.end) {
      throw FormatError(f, 0,
                        scan + ": the binary section ends after " + std::to_string(done) + " of " +
                            std::to_string(count) + " records");
    }
    uint8_t h[4];
    r.Read(pos, 4, h, at);
    const uint64_t length = uint64_t(e57::LoadLe<uint16_t>(h + 2)) + 1;
    if (pos + length > s.end) throw FormatError(f, 0, at + ": runs past the section's end");
    if (h[0] == 1) {
      packet.resize(length);
      r.Read(pos, length, packet.data(), at);
      if (length < 6) throw FormatError(f, 0, at + ": data packet shorter than its header");
      const uint16_t streams_n = e57::LoadLe<uint16_t>(packet.data() + 4);
      if (streams_n != nf) {
        throw FormatError(f, 0,
                          at + ": " + std::to_string(streams_n) +
                              " bytestreams, the prototype has " + std::to_string(nf) + " fields");
      }
      size_t at_byte = 6 + 2 * nf;
      if (at_byte > length) throw FormatError(f, 0, at + ": bytestream lengths cut short");
      for (size_t i = 0; i < nf; ++i) {
        const size_t n = e57::LoadLe<uint16_t>(packet.data() + 6 + 2 * i);
        if (at_byte + n > length) {
          throw FormatError(f, 0,
                            at + ": bytestream " + std::to_string(i) + " (" + d.fields[i].name +
                                ") runs past the packet");
        }
        streams[i].Append(packet.data() + at_byte, n);
        at_byte += n;
      }
      uint64_t ready = count - done;
      for (size_t i = 0; i < nf; ++i) {
        ready = std::min(ready, streams[i].Available(d.fields[i].bits));
      }
      AppendRecords(streams, d, ro, index, ready, c, &rec);
      for (auto& st : streams) st.Compact();
      done += ready;
    } else if (h[0] != 0 && h[0] != 2) {  // 0 = index packet, 2 = empty packet: skipped
      throw FormatError(f, 0, at + ": unknown packet type " + std::to_string(h[0]));
    }
    pos += length;
  }
}

E57Data Read(const std::string& path, bool points) {
  e57::PagedReader r(path);
  E57Data out;
  out.header = ReadHeader(r);
  const std::string xml = r.Read(e57::LogicalFromPhysical(out.header.xml_physical_offset),
                                 size_t(out.header.xml_logical_length), "XML section");
  e57::FileDesc desc = e57::ParseE57Xml(path, xml);
  out.guid = desc.guid;
  out.coordinate_metadata = desc.coordinate_metadata;
  out.creation_gps_time = desc.creation_gps_time;
  out.images2d = desc.images2d;
  if (desc.images2d > 0) {
    out.notes.push_back(path + ": " + std::to_string(desc.images2d) +
                        " images2D ignored (only data3D point clouds are read)");
  }
  Columns c;
  bool any_i = false, any_c = false, any_t = false, any_rc = false;
  for (size_t i = 0; i < desc.scans.size(); ++i) {
    ScanDesc& d = desc.scans[i];
    const Section s = ReadSectionHeader(r, d, i);
    d.info.first_point = c.xyz.size();
    if (points) ReadPoints(r, d, s, i, &c);
    d.info.point_count = c.xyz.size() - d.info.first_point;
    any_i = any_i || d.info.has_intensity;
    any_c = any_c || d.info.has_color;
    any_t = any_t || d.info.has_time;
    any_rc = any_rc || d.info.has_row_column;
    out.scans.push_back(d.info);
  }
  PointCloud& cloud = out.cloud;
  cloud.position_type = ScalarType::kFloat64;
  cloud.xyz = std::move(c.xyz);
  auto add = [&cloud](const char* name, ScalarType t, std::vector<double>* v) {
    cloud.fields.push_back(ScalarField{name, t, std::move(*v)});
  };
  add("scan_index", ScalarType::kUInt16, &c.scan);
  if (any_i) add("intensity", ScalarType::kFloat32, &c.intensity);
  if (any_c) {
    add("red", ScalarType::kUInt16, &c.rgb[0]);
    add("green", ScalarType::kUInt16, &c.rgb[1]);
    add("blue", ScalarType::kUInt16, &c.rgb[2]);
  }
  if (any_t) add("time", ScalarType::kFloat64, &c.time);
  if (any_rc) {
    add("row_index", ScalarType::kInt32, &c.row);
    add("column_index", ScalarType::kInt32, &c.column);
  }
  return out;
}

}  // namespace

E57Data ReadE57(const std::string& path) { return Read(path, true); }
E57Data ReadE57Info(const std::string& path) { return Read(path, false); }

}  // namespace hm::formats
