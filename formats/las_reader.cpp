// LAS reader: versions 1.0-1.4, point data record formats 0-3 and 6-8 (what mobile mappers and
// TLS exports produce). Byte offsets are those of ASPRS LAS 1.4 R15.
#include <sys/mman.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <new>
#include <stdexcept>
#include <vector>

#include "formats/error.h"
#include "formats/las.h"
#include "formats/las_internal.h"
#include "formats/laz_file.h"

namespace hm::formats {
namespace {

using internal::Get;
using internal::GetFixed;

constexpr size_t kLegacyHeaderSize = 227;    // LAS 1.0-1.2 public header block
constexpr size_t kRecordsPerRead = 1 << 16;  // bounds the read buffer

// Minimum record length of each supported PDRF; 0 = unsupported.
int MinRecordLength(int format) {
  switch (format) {
    case 0:
      return 20;
    case 1:
      return 28;
    case 2:
      return 26;
    case 3:
      return 34;
    case 6:
      return 30;
    case 7:
      return 36;
    case 8:
      return 38;
    default:
      return 0;
  }
}

bool HasGpsTime(int f) { return f == 1 || f == 3 || f >= 6; }
int RgbOffset(int f) {
  switch (f) {
    case 2:
      return 20;
    case 3:
      return 28;
    case 7:
    case 8:
      return 30;
    default:
      return -1;
  }
}

// Asks the kernel to back [p, p + bytes) with transparent huge pages (Debian's default THP mode
// is "madvise": only on request). Filling a cloud's fields touches ~160 bytes per point of
// fresh memory; with 4 KiB pages the page faults cost as much as decoding LAZ.
void PreferHugePages(void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

// Sizes every field of `c` to n zeros, a field per thread: zeroing ~136 bytes per point of
// fresh memory is a large part of reading a cloud, and it parallelises only across fields.
void SizeFields(PointCloud* c, size_t n) {
  bool failed = false;  // no exception may leave an OpenMP region
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < static_cast<int>(c->fields.size()); ++k) {
    std::vector<double>& v = c->fields[size_t(k)].values;
    try {
      v.reserve(n);
      PreferHugePages(v.data(), n * sizeof(double));
      v.resize(n);
    } catch (const std::exception&) {
#pragma omp atomic write
      failed = true;
    }
  }
  if (failed) throw std::bad_alloc();
}

class Input {
 public:
  explicit Input(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw FormatError(path, 0, "cannot open LAS file");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<uint64_t>(in_.tellg());
  }
  uint64_t size() const { return size_; }
  // Reads n bytes at `pos`; `what` names the part for the truncation message.
  void Read(uint64_t pos, size_t n, std::vector<char>* buf, const std::string& what) {
    if (pos > size_ || n > size_ - pos) {
      throw FormatError(path_, 0,
                        "truncated " + what + ": needs bytes " + std::to_string(pos) + ".." +
                            std::to_string(pos + n) + ", file has " + std::to_string(size_));
    }
    buf->resize(n);
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(buf->data(), static_cast<std::streamsize>(n));
    if (!in_) throw FormatError(path_, 0, "read error in " + what);
  }

 private:
  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
};

LasHeader ParseHeader(Input* in, const std::string& path) {
  std::vector<char> b;
  if (in->size() < 4) throw FormatError(path, 0, "not a LAS file (shorter than its signature)");
  in->Read(0, 4, &b, "signature");
  if (std::string(b.data(), 4) != "LASF") {
    throw FormatError(path, 0, "not a LAS file: signature is not 'LASF'");
  }
  in->Read(0, kLegacyHeaderSize, &b, "public header block");
  const char* p = b.data();
  LasHeader h;
  h.file_source_id = Get<uint16_t>(p + 4);
  h.global_encoding = Get<uint16_t>(p + 6);
  h.version_major = Get<uint8_t>(p + 24);
  h.version_minor = Get<uint8_t>(p + 25);
  if (h.version_major != 1 || h.version_minor > 4) {
    throw FormatError(path, 0,
                      "unsupported LAS version " + std::to_string(h.version_major) + "." +
                          std::to_string(h.version_minor));
  }
  h.system_identifier = GetFixed(p + 26, 32);
  h.generating_software = GetFixed(p + 58, 32);
  h.creation_day_of_year = Get<uint16_t>(p + 90);
  h.creation_year = Get<uint16_t>(p + 92);
  h.header_size = Get<uint16_t>(p + 94);
  h.offset_to_points = Get<uint32_t>(p + 96);
  const uint32_t vlr_count = Get<uint32_t>(p + 100);
  const uint8_t format_byte = Get<uint8_t>(p + 104);
  if (format_byte & 0x40) {
    throw FormatError(path, 0,
                      "point format bit 6 set: old-style (LASzip 1.x) compression is not "
                      "supported; decompress it first (e.g. with laszip or PDAL)");
  }
  h.laz = (format_byte & 0x80) != 0;
  h.point_format = format_byte & 0x3F;
  h.record_length = Get<uint16_t>(p + 105);
  h.legacy_point_count = Get<uint32_t>(p + 107);
  for (int i = 0; i < 5; ++i) h.legacy_points_by_return[i] = Get<uint32_t>(p + 111 + 4 * i);
  for (int k = 0; k < 3; ++k) {
    h.scale[k] = Get<double>(p + 131 + 8 * k);
    h.offset[k] = Get<double>(p + 155 + 8 * k);
    h.max[k] = Get<double>(p + 179 + 16 * k);
    h.min[k] = Get<double>(p + 187 + 16 * k);
  }
  const size_t needed = h.version_minor >= 4 ? internal::kLasHeaderSize14 : kLegacyHeaderSize;
  if (h.header_size < needed) {
    throw FormatError(path, 0,
                      "header size " + std::to_string(h.header_size) + " is below the " +
                          std::to_string(needed) + " bytes of LAS 1." +
                          std::to_string(h.version_minor));
  }
  h.point_count = h.legacy_point_count;
  for (int i = 0; i < 5; ++i) h.points_by_return[i] = h.legacy_points_by_return[i];
  uint64_t evlr_start = 0;
  uint32_t evlr_count = 0;
  if (h.version_minor >= 4) {
    in->Read(0, internal::kLasHeaderSize14, &b, "LAS 1.4 public header block");
    p = b.data();
    evlr_start = Get<uint64_t>(p + 235);
    evlr_count = Get<uint32_t>(p + 243);
    // Some writers fill only the legacy counts; R15 makes the 64-bit ones authoritative.
    if (Get<uint64_t>(p + 247) != 0 || h.legacy_point_count == 0) {
      h.point_count = Get<uint64_t>(p + 247);
      for (int i = 0; i < 15; ++i) h.points_by_return[i] = Get<uint64_t>(p + 255 + 8 * i);
    }
  }
  const int min_len = MinRecordLength(h.point_format);
  if (min_len == 0) {
    const int pf = h.point_format;
    throw FormatError(path, 0,
                      "unsupported point data record format " + std::to_string(pf) +
                          (pf > 10 ? " (not defined by LAS 1.4, whose formats are 0-10)"
                                   : " (waveform packets)") +
                          " (supported: 0-3, 6-8" + (h.laz ? "; in LAZ: 6-7)" : ")"));
  }
  if (h.record_length < min_len) {
    throw FormatError(path, 0,
                      "point record length " + std::to_string(h.record_length) + " is below the " +
                          std::to_string(min_len) + " bytes of format " +
                          std::to_string(h.point_format));
  }
  for (int k = 0; k < 3; ++k) {
    if (!(h.scale[k] > 0.0) || !std::isfinite(h.offset[k])) {
      throw FormatError(path, 0, "bad scale or offset on axis " + std::to_string(k));
    }
  }
  // VLRs between the header and the points; EVLRs after the points (1.4).
  uint64_t pos = h.header_size;
  for (uint32_t i = 0; i < vlr_count; ++i) {
    in->Read(pos, internal::kVlrHeaderSize, &b, "VLR " + std::to_string(i) + " header");
    LasVlr v;
    v.user_id = GetFixed(b.data() + 2, 16);
    v.record_id = Get<uint16_t>(b.data() + 18);
    uint16_t len = Get<uint16_t>(b.data() + 20);
    v.description = GetFixed(b.data() + 22, 32);
    pos += internal::kVlrHeaderSize;
    if (pos + len > h.offset_to_points) {
      throw FormatError(path, 0, "VLR " + std::to_string(i) + " runs past the point data");
    }
    in->Read(pos, len, &b, "VLR " + std::to_string(i) + " payload");
    v.data.assign(b.data(), len);
    pos += len;
    h.vlrs.push_back(std::move(v));
  }
  for (uint32_t i = 0; i < evlr_count && evlr_start != 0; ++i) {
    in->Read(evlr_start, internal::kEvlrHeaderSize, &b, "EVLR " + std::to_string(i) + " header");
    LasVlr v;
    v.extended = true;
    v.user_id = GetFixed(b.data() + 2, 16);
    v.record_id = Get<uint16_t>(b.data() + 18);
    uint64_t len = Get<uint64_t>(b.data() + 20);
    v.description = GetFixed(b.data() + 28, 32);
    evlr_start += internal::kEvlrHeaderSize;
    in->Read(evlr_start, static_cast<size_t>(len), &b, "EVLR " + std::to_string(i) + " payload");
    v.data.assign(b.data(), b.size());
    evlr_start += len;
    h.vlrs.push_back(std::move(v));
  }
  bool laszip_vlr = false;
  for (const LasVlr& v : h.vlrs) {
    if (v.user_id == "LASF_Projection" && v.record_id == 2112) {
      ++h.wkt_record_count;
      if (h.wkt.empty()) h.wkt = GetFixed(v.data.data(), v.data.size());
    }
    if (h.laz && !v.extended && v.user_id == internal::kLaszipUserId &&
        v.record_id == internal::kLaszipRecordId) {
      h.laz_chunk_points =
          internal::ParseLaszipVlr(v.data, h.point_format, h.record_length, path).chunk_points;
      laszip_vlr = true;
    }
  }
  if (h.laz && !laszip_vlr) {
    throw FormatError(path, 0, "LAZ point data (point format bit 7) but no LASzip VLR");
  }
  return h;
}

}  // namespace

LasHeader ReadLasHeader(const std::string& path) {
  Input in(path);
  return ParseHeader(&in, path);
}

namespace {
LasData ReadLasPoints(const std::string& path);
}  // namespace

LasData ReadLas(const std::string& path) {
  try {
    return ReadLasPoints(path);
  } catch (const std::bad_alloc&) {  // a count the file's size allows but memory does not
    throw FormatError(path, 0,
                      "not enough memory for the " +
                          std::to_string(ReadLasHeader(path).point_count) +
                          " points the header declares");
  } catch (const std::length_error&) {
    throw FormatError(path, 0,
                      "the header's " + std::to_string(ReadLasHeader(path).point_count) +
                          " points exceed what this machine can address");
  }
}

namespace {
LasData ReadLasPoints(const std::string& path) {
  Input in(path);
  LasData d;
  d.header = ParseHeader(&in, path);
  const LasHeader& h = d.header;
  const int f = h.point_format;
  const bool extended = f >= 6;
  const uint64_t n = h.point_count;
  const uint64_t len = h.record_length;
  std::unique_ptr<internal::LazChunkReader> laz;
  if (h.laz) {
    laz = std::make_unique<internal::LazChunkReader>(path, h.offset_to_points, n,
                                                     internal::LaszipInfo{h.laz_chunk_points, len});
  } else if (n > (in.size() - std::min<uint64_t>(in.size(), h.offset_to_points)) / len) {
    throw FormatError(path, 0,
                      "truncated point data: the header declares " + std::to_string(n) +
                          " records of " + std::to_string(len) + " bytes from offset " +
                          std::to_string(h.offset_to_points) + ", the file has " +
                          std::to_string(in.size()) + " bytes");
  }
  PointCloud& c = d.cloud;
  c.position_type = ScalarType::kFloat64;
  c.xyz.reserve(n);
  PreferHugePages(c.xyz.data(), n * sizeof(Eigen::Vector3d));
  c.xyz.resize(n);  // not initialised (Eigen): first written by the parallel loop below
  using T = ScalarType;
  // Which fields this format has, in this order; their values are sized below, at once.
  auto add = [&c](bool present, const char* name, ScalarType type) {
    if (!present) return -1;
    c.fields.push_back(ScalarField{name, type, {}});
    return static_cast<int>(c.fields.size()) - 1;
  };
  const bool colour = RgbOffset(f) >= 0;
  const int fi[] = {add(true, "intensity", T::kUInt16),
                    add(true, "return_number", T::kUInt8),
                    add(true, "number_of_returns", T::kUInt8),
                    add(true, "classification", T::kUInt8),
                    add(true, "classification_flags", T::kUInt8),
                    add(true, "scan_direction", T::kUInt8),
                    add(true, "edge_of_flight_line", T::kUInt8),
                    add(true, "user_data", T::kUInt8),
                    add(true, "scan_angle_deg", T::kFloat32),
                    add(true, "point_source_id", T::kUInt16),
                    add(extended, "scanner_channel", T::kUInt8),
                    add(HasGpsTime(f), "gps_time", T::kFloat64),
                    add(colour, "red", T::kUInt16),
                    add(colour, "green", T::kUInt16),
                    add(colour, "blue", T::kUInt16),
                    add(f == 8, "nir", T::kUInt16)};
  SizeFields(&c, n);
  auto at = [&c, &fi](int k) {
    return fi[k] < 0 ? nullptr : c.fields[size_t(fi[k])].values.data();
  };
  double *intensity = at(0), *ret = at(1), *nret = at(2), *cls = at(3), *flags = at(4);
  double *dir = at(5), *edge = at(6), *user = at(7), *angle = at(8), *src = at(9);
  double *chan = at(10), *gps = at(11), *nir = at(15);
  double* rgb[3] = {at(12), at(13), at(14)};
  std::vector<char> buf;
  for (uint64_t begin = 0, count = 0; begin < n; begin += count) {
    if (laz) {
      count = laz->Next(&buf);  // whole chunks, decompressed in parallel
      if (count == 0 || begin + count > n) {
        throw FormatError(path, 0, "LAZ chunks hold fewer points than the header's count");
      }
    } else {
      count = std::min<uint64_t>(kRecordsPerRead, n - begin);
      in.Read(h.offset_to_points + begin * len, static_cast<size_t>(count * len), &buf,
              "point data");
    }
    // Records convert independently: in parallel, as LAZ chunks decompress in parallel.
#pragma omp parallel for schedule(static)
    for (int64_t j = 0; j < static_cast<int64_t>(count); ++j) {
      const char* r = buf.data() + j * len;
      const uint64_t i = begin + j;
      for (int k = 0; k < 3; ++k) {
        c.xyz[i][k] = Get<int32_t>(r + 4 * k) * h.scale[k] + h.offset[k];
      }
      intensity[i] = Get<uint16_t>(r + 12);
      const uint8_t b14 = Get<uint8_t>(r + 14);
      const uint8_t b15 = Get<uint8_t>(r + 15);
      if (extended) {
        ret[i] = b14 & 0x0F;
        nret[i] = b14 >> 4;
        flags[i] = b15 & 0x0F;
        chan[i] = (b15 >> 4) & 0x03;
        dir[i] = (b15 >> 6) & 1;
        edge[i] = (b15 >> 7) & 1;
        cls[i] = Get<uint8_t>(r + 16);
        user[i] = Get<uint8_t>(r + 17);
        angle[i] = Get<int16_t>(r + 18) * 0.006;
        src[i] = Get<uint16_t>(r + 20);
        gps[i] = Get<double>(r + 22);
      } else {
        ret[i] = b14 & 0x07;
        nret[i] = (b14 >> 3) & 0x07;
        dir[i] = (b14 >> 6) & 1;
        edge[i] = (b14 >> 7) & 1;
        cls[i] = b15 & 0x1F;
        // Legacy synthetic / key-point / withheld bits map onto bits 0-2 of the 1.4 flags.
        flags[i] = (b15 >> 5) & 0x07;
        angle[i] = Get<int8_t>(r + 16);
        user[i] = Get<uint8_t>(r + 17);
        src[i] = Get<uint16_t>(r + 18);
        if (gps != nullptr) gps[i] = Get<double>(r + 20);
      }
      if (rgb[0] != nullptr) {
        const int o = RgbOffset(f);
        for (int k = 0; k < 3; ++k) rgb[k][i] = Get<uint16_t>(r + o + 2 * k);
      }
      if (nir != nullptr) nir[i] = Get<uint16_t>(r + 36);
    }
  }
  return d;
}

}  // namespace
}  // namespace hm::formats
