#include "formats/pcd.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "formats/atomic_file.h"
#include "formats/binary_io.h"
#include "formats/csv.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

struct PcdHeader {
  std::vector<std::string> names;
  std::vector<ScalarType> types;
  size_t width = 0, height = 1, points = 0;
  bool have_points = false;
  PcdEncoding encoding = PcdEncoding::kAscii;
  size_t data_offset = 0;  // byte offset of the body
};

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  std::string s;
  while (in >> s) w.push_back(s);
  return w;
}

size_t ParseCount(const std::string& s, const std::string& path, int line, const char* what) {
  long long v = 0;
  if (!ParseInt64(s, &v) || v < 0) {
    throw FormatError(path, line, std::string("bad ") + what + " value '" + s + "'");
  }
  return static_cast<size_t>(v);
}

PcdHeader ParseHeader(const std::string& bytes, const std::string& path) {
  PcdHeader h;
  std::vector<int> sizes;
  std::vector<char> letters;
  size_t pos = 0;
  int line_no = 0;
  bool have_fields = false, have_data = false;
  while (pos < bytes.size() && !have_data) {
    size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos) nl = bytes.size();
    std::string line = bytes.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    std::vector<std::string> w = Words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string& key = w[0];
    if (key == "VERSION") {
      // 0.7 and the older ".7" spelling are both accepted.
    } else if (key == "FIELDS" || key == "COLUMNS") {
      h.names.assign(w.begin() + 1, w.end());
      have_fields = true;
    } else if (key == "SIZE") {
      for (size_t i = 1; i < w.size(); ++i) {
        sizes.push_back(static_cast<int>(ParseCount(w[i], path, line_no, "SIZE")));
      }
    } else if (key == "TYPE") {
      for (size_t i = 1; i < w.size(); ++i) letters.push_back(w[i].empty() ? '?' : w[i][0]);
    } else if (key == "COUNT") {
      for (size_t i = 1; i < w.size(); ++i) {
        if (w[i] != "1") {
          throw FormatError(
              path, line_no,
              "COUNT other than 1 is not supported (field " + std::to_string(i) + ")");
        }
      }
    } else if (key == "WIDTH") {
      h.width = ParseCount(w.size() > 1 ? w[1] : "", path, line_no, "WIDTH");
    } else if (key == "HEIGHT") {
      h.height = ParseCount(w.size() > 1 ? w[1] : "", path, line_no, "HEIGHT");
    } else if (key == "VIEWPOINT") {
      // The sensor origin; session clouds are already in the LiDAR frame, so it is ignored.
    } else if (key == "POINTS") {
      h.points = ParseCount(w.size() > 1 ? w[1] : "", path, line_no, "POINTS");
      h.have_points = true;
    } else if (key == "DATA") {
      std::string enc = w.size() > 1 ? w[1] : "";
      if (enc == "ascii")
        h.encoding = PcdEncoding::kAscii;
      else if (enc == "binary")
        h.encoding = PcdEncoding::kBinary;
      else if (enc == "binary_compressed")
        h.encoding = PcdEncoding::kBinaryCompressed;
      else
        throw FormatError(path, line_no, "unknown DATA encoding '" + enc + "'");
      have_data = true;
    } else {
      throw FormatError(path, line_no, "unknown header keyword '" + key + "'");
    }
  }
  if (!have_fields) throw FormatError(path, 0, "header has no FIELDS line");
  if (!have_data) throw FormatError(path, 0, "header has no DATA line (truncated header?)");
  if (sizes.size() != h.names.size() || letters.size() != h.names.size()) {
    throw FormatError(path, 0, "FIELDS, SIZE and TYPE must list the same number of entries");
  }
  for (size_t i = 0; i < h.names.size(); ++i) {
    ScalarType t;
    if (!ScalarFromPcd(letters[i], sizes[i], &t)) {
      throw FormatError(path, 0, "unsupported TYPE/SIZE for field '" + h.names[i] + "'");
    }
    h.types.push_back(t);
  }
  // Bounded before multiplying: a header may say anything, and a wrapped product would pass.
  if (h.height != 0 && h.width > std::numeric_limits<size_t>::max() / h.height) {
    throw FormatError(path, 0, "WIDTH*HEIGHT overflows");
  }
  if (!h.have_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height) {
    throw FormatError(path, 0, "POINTS (" + std::to_string(h.points) + ") != WIDTH*HEIGHT");
  }
  h.data_offset = pos;
  return h;
}

// Copies one scalar column out of packed records into doubles: the hot loop of PCD reading,
// specialized per type so there is no per-value dispatch.
template <typename T>
void ExtractColumnT(const uint8_t* src, size_t src_stride, size_t n, double* dst,
                    size_t dst_stride) {
  for (size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, src + i * src_stride, sizeof(T));
    dst[i * dst_stride] = static_cast<double>(v);
  }
}

void ExtractColumn(ScalarType t, const uint8_t* src, size_t src_stride, size_t n, double* dst,
                   size_t dst_stride) {
  switch (t) {
    case ScalarType::kInt8:
      return ExtractColumnT<int8_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kUInt8:
      return ExtractColumnT<uint8_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kInt16:
      return ExtractColumnT<int16_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kUInt16:
      return ExtractColumnT<uint16_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kInt32:
      return ExtractColumnT<int32_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kUInt32:
      return ExtractColumnT<uint32_t>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kFloat32:
      return ExtractColumnT<float>(src, src_stride, n, dst, dst_stride);
    case ScalarType::kFloat64:
      return ExtractColumnT<double>(src, src_stride, n, dst, dst_stride);
  }
}

}  // namespace

PointCloud ParsePcd(const std::string& bytes, const std::string& path) {
  PcdHeader h = ParseHeader(bytes, path);
  const size_t nf = h.names.size();
  int ix = -1, iy = -1, iz = -1;
  for (size_t f = 0; f < nf; ++f) {
    if (h.names[f] == "x") ix = int(f);
    if (h.names[f] == "y") iy = int(f);
    if (h.names[f] == "z") iz = int(f);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw FormatError(path, 0, "fields x, y and z are required");
  size_t point_size = 0;
  std::vector<size_t> offsets(nf);
  for (size_t f = 0; f < nf; ++f) {
    offsets[f] = point_size;
    point_size += ScalarSize(h.types[f]);
  }
  // Checked before anything is allocated for the points: a few header bytes must not make the
  // reader reserve gigabytes. An ascii point takes at least one character and one separator
  // per field; a binary one point_size bytes; a compressed body says its raw size.
  const size_t body = h.data_offset;
  const size_t body_bytes = bytes.size() - std::min(body, bytes.size());
  const size_t min_point_bytes = h.encoding == PcdEncoding::kAscii ? 2 * nf : point_size;
  if (h.encoding != PcdEncoding::kBinaryCompressed &&
      h.points > (body_bytes + 1) / min_point_bytes) {
    throw FormatError(path, 0,
                      "truncated: header declares " + std::to_string(h.points) +
                          " points, the body has " + std::to_string(body_bytes) + " bytes");
  }
  uint32_t csize = 0, usize = 0;  // binary_compressed: compressed and raw body sizes
  if (h.encoding == PcdEncoding::kBinaryCompressed) {
    if (h.points > std::numeric_limits<uint32_t>::max() / point_size) {
      throw FormatError(path, 0, "POINTS (" + std::to_string(h.points) + ") too large");
    }
    if (body_bytes < 8) throw FormatError(path, 0, "truncated compressed header");
    std::memcpy(&csize, bytes.data() + body, 4);
    std::memcpy(&usize, bytes.data() + body + 4, 4);
    if (body_bytes - 8 < csize) throw FormatError(path, 0, "truncated compressed body");
    if (usize != point_size * h.points) {
      throw FormatError(path, 0, "compressed body size does not match POINTS");
    }
    // LZF's longest back reference, 3 bytes, yields 264: no stream expands more than 88 times.
    if (usize / 88 > csize) {
      throw FormatError(path, 0, "compressed body too short for its declared raw size");
    }
  }
  PointCloud cloud;
  cloud.position_type = h.types[ix];
  cloud.xyz.resize(h.points);
  std::vector<int> field_slot(nf, -1);
  for (size_t f = 0; f < nf; ++f) {
    if (int(f) == ix || int(f) == iy || int(f) == iz) continue;
    field_slot[f] = int(cloud.fields.size());
    cloud.fields.push_back(ScalarField{h.names[f], h.types[f], std::vector<double>(h.points)});
  }
  auto set_value = [&](size_t pt, size_t f, double v) {
    if (int(f) == ix)
      cloud.xyz[pt].x() = v;
    else if (int(f) == iy)
      cloud.xyz[pt].y() = v;
    else if (int(f) == iz)
      cloud.xyz[pt].z() = v;
    else
      cloud.fields[field_slot[f]].values[pt] = v;
  };
  // Where field f's values go: a coordinate of xyz (stride 3) or a scalar field (stride 1).
  auto column = [&](size_t f) -> double* {
    if (int(f) == ix) return cloud.xyz.empty() ? nullptr : &cloud.xyz[0].x();
    if (int(f) == iy) return cloud.xyz.empty() ? nullptr : &cloud.xyz[0].y();
    if (int(f) == iz) return cloud.xyz.empty() ? nullptr : &cloud.xyz[0].z();
    return cloud.fields[field_slot[f]].values.data();
  };
  auto column_stride = [&](size_t f) -> size_t {
    return int(f) == ix || int(f) == iy || int(f) == iz ? 3 : 1;
  };
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "xyz must be packed doubles");
  if (h.encoding == PcdEncoding::kAscii) {
    std::istringstream in(bytes.substr(body));
    std::string line;
    size_t pt = 0;
    while (pt < h.points && std::getline(in, line)) {
      std::vector<std::string> w = Words(line);
      if (w.empty()) continue;
      if (w.size() != nf) {
        throw FormatError(path, 0,
                          "point " + std::to_string(pt) + " has " + std::to_string(w.size()) +
                              " values, expected " + std::to_string(nf));
      }
      for (size_t f = 0; f < nf; ++f) {
        double v = 0;  // set by ParseDouble or below (GCC cannot tell when inlined)
        if (!ParseDouble(w[f], &v) && w[f] != "nan") {
          throw FormatError(path, 0, "point " + std::to_string(pt) + ": bad number '" + w[f] + "'");
        }
        if (w[f] == "nan") v = std::nan("");
        set_value(pt, f, v);
      }
      ++pt;
    }
    if (pt != h.points) {
      throw FormatError(path, 0,
                        "truncated: header declares " + std::to_string(h.points) +
                            " points, body has " + std::to_string(pt));
    }
  } else if (h.encoding == PcdEncoding::kBinary) {
    if (bytes.size() < body + point_size * h.points) {
      throw FormatError(path, 0,
                        "truncated: header declares " + std::to_string(h.points) + " points (" +
                            std::to_string(point_size * h.points) + " bytes), body has " +
                            std::to_string(bytes.size() - body));
    }
    const uint8_t* p = reinterpret_cast<const uint8_t*>(bytes.data()) + body;
    for (size_t f = 0; f < nf; ++f) {
      ExtractColumn(h.types[f], p + offsets[f], point_size, h.points, column(f), column_stride(f));
    }
  } else {
    std::string raw;
    try {
      raw = LzfDecompress(bytes.substr(body + 8, csize), usize);
    } catch (const std::exception& e) {
      throw FormatError(path, 0, std::string("corrupt compressed body: ") + e.what());
    }
    // binary_compressed stores fields one after another (structure of arrays).
    const uint8_t* base = reinterpret_cast<const uint8_t*>(raw.data());
    size_t field_start = 0;
    for (size_t f = 0; f < nf; ++f) {
      const size_t sz = size_t(ScalarSize(h.types[f]));
      ExtractColumn(h.types[f], base + field_start, sz, h.points, column(f), column_stride(f));
      field_start += sz * h.points;
    }
  }
  return cloud;
}

PointCloud ReadPcd(const std::string& path) { return ParsePcd(ReadFile(path), path); }

std::string EncodePcd(const PointCloud& cloud, PcdEncoding encoding) {
  cloud.CheckConsistent();
  const size_t n = cloud.size();
  std::vector<ScalarType> types(3, cloud.position_type);
  std::vector<std::string> names = {"x", "y", "z"};
  for (const auto& f : cloud.fields) {
    names.push_back(f.name);
    types.push_back(f.type);
  }
  std::ostringstream hdr;
  hdr << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& s : names) hdr << ' ' << s;
  hdr << "\nSIZE";
  for (auto t : types) hdr << ' ' << ScalarSize(t);
  hdr << "\nTYPE";
  for (auto t : types) hdr << ' ' << PcdTypeLetter(t);
  hdr << "\nCOUNT";
  for (size_t i = 0; i < types.size(); ++i) hdr << " 1";
  hdr << "\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ";
  auto value = [&cloud](size_t pt, size_t f) -> double {
    if (f < 3) return cloud.xyz[pt][int(f)];
    return cloud.fields[f - 3].values[pt];
  };
  std::string out;
  if (encoding == PcdEncoding::kAscii) {
    hdr << "ascii\n";
    out = hdr.str();
    for (size_t pt = 0; pt < n; ++pt) {
      for (size_t f = 0; f < names.size(); ++f) {
        if (f) out += ' ';
        double v = value(pt, f);
        out += types[f] == ScalarType::kFloat32 ? FormatDouble(double(float(v))) : FormatDouble(v);
      }
      out += '\n';
    }
  } else if (encoding == PcdEncoding::kBinary) {
    hdr << "binary\n";
    out = hdr.str();
    size_t stride = 0;
    for (auto t : types) stride += size_t(ScalarSize(t));
    out.reserve(out.size() + n * stride);
    for (size_t pt = 0; pt < n; ++pt) {
      for (size_t f = 0; f < names.size(); ++f) internal::StoreScalar(&out, value(pt, f), types[f]);
    }
  } else {
    hdr << "binary_compressed\n";
    out = hdr.str();
    std::string raw;
    for (size_t f = 0; f < names.size(); ++f) {
      for (size_t pt = 0; pt < n; ++pt) internal::StoreScalar(&raw, value(pt, f), types[f]);
    }
    std::string comp = LzfCompress(raw);
    uint32_t csize = uint32_t(comp.size()), usize = uint32_t(raw.size());
    out.append(reinterpret_cast<const char*>(&csize), 4);
    out.append(reinterpret_cast<const char*>(&usize), 4);
    out += comp;
  }
  return out;
}

void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  WriteFileAtomic(path, EncodePcd(cloud, encoding));
}

}  // namespace hm::formats
