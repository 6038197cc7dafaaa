// LAS 1.4 writer (PDRF 7). Byte offsets below are those of ASPRS LAS 1.4 R15, "Public Header
// Block" and "Point Data Record Format 7"; docs/las-format.md lists them with the rules.
#include "formats/las.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/las_internal.h"
#include "formats/laz_file.h"

namespace hm::formats {
namespace {

using internal::kLasHeaderSize14;
using internal::kPdrf7Length;
using internal::kVlrHeaderSize;
using internal::Put;
using internal::PutFixed;

// Points converted per step in Write(PointCloud): bounds the transient LasPoint vector.
constexpr size_t kCloudChunk = 1 << 16;

std::string WktRecord(const std::string& wkt) {
  // R15: the WKT record holds a null-terminated string; the terminator counts in the length.
  std::string rec;
  Put<uint16_t>(&rec, 0);  // reserved
  PutFixed(&rec, "LASF_Projection", 16);
  Put<uint16_t>(&rec, 2112);
  Put<uint16_t>(&rec, static_cast<uint16_t>(wkt.size() + 1));
  PutFixed(&rec, "OGC coordinate system WKT", 32);
  rec += wkt;
  rec.push_back('\0');
  return rec;
}

// Reads field f of point i as an integer within [lo, hi]; `fallback` when absent. `base` is
// the number of points written before this cloud, so the message names the file's point.
long long IntField(const ScalarField* f, size_t i, long long lo, long long hi, long long fallback,
                   const std::string& path, uint64_t base) {
  if (f == nullptr) return fallback;
  const double v = f->values[i];
  // Fields hold whole numbers almost always: a truncating conversion is exact for them and far
  // cheaper than llround (a libm call per field of every point).
  const long long t = v >= lo && v <= hi ? static_cast<long long>(v) : lo - 1;
  if (t >= lo && static_cast<double>(t) == v) return t;
  if (!std::isfinite(v) || v < lo - 0.5 || v > hi + 0.5) {
    throw FormatError(path, 0,
                      "field '" + f->name + "' of point " + std::to_string(base + i) + " is " +
                          std::to_string(v) + ", outside " + std::to_string(lo) + ".." +
                          std::to_string(hi));
  }
  return std::llround(v);
}

// Validates one point and writes its 36-byte PDRF 7 record to `out`; returns why it is
// invalid (empty when valid). `q` receives the stored integer coordinates.
std::string EncodeRecord(const LasPoint& p, const Eigen::Vector3d& offset, double inv,
                         std::array<int32_t, 3>* q, char* out) {
  for (int k = 0; k < 3; ++k) {
    const double s = (p.xyz[k] - offset[k]) * inv;
    if (!std::isfinite(s) || s < std::numeric_limits<int32_t>::min() ||
        s > std::numeric_limits<int32_t>::max()) {
      return "coordinate " + std::to_string(p.xyz[k]) +
             " does not fit in int32 with this offset and scale";
    }
    (*q)[k] = static_cast<int32_t>(std::llround(s));
  }
  if (p.return_number < 1 || p.return_number > 15 || p.number_of_returns < 1 ||
      p.number_of_returns > 15) {
    return "return number / number of returns must be 1..15";
  }
  if (p.classification_flags > 15 || p.scanner_channel > 3) {
    return "classification flags must be 0..15 and scanner channel 0..3";
  }
  if (p.scan_angle < -30000 || p.scan_angle > 30000) return "scan angle beyond +-180 degrees";
  if (!std::isfinite(p.gps_time)) return "GPS time is not finite";
  const uint8_t b14 = static_cast<uint8_t>(p.return_number | (p.number_of_returns << 4));
  const uint8_t b15 =
      static_cast<uint8_t>(p.classification_flags | (p.scanner_channel << 4) |
                           (p.scan_direction ? 0x40 : 0) | (p.edge_of_flight_line ? 0x80 : 0));
  std::memcpy(out, q->data(), 12);
  std::memcpy(out + 12, &p.intensity, 2);
  out[14] = static_cast<char>(b14);
  out[15] = static_cast<char>(b15);
  out[16] = static_cast<char>(p.classification);
  out[17] = static_cast<char>(p.user_data);
  std::memcpy(out + 18, &p.scan_angle, 2);
  std::memcpy(out + 20, &p.point_source_id, 2);
  std::memcpy(out + 22, &p.gps_time, 8);
  std::memcpy(out + 30, &p.red, 2);
  std::memcpy(out + 32, &p.green, 2);
  std::memcpy(out + 34, &p.blue, 2);
  return std::string();
}

}  // namespace

LasWriter::LasWriter(const std::string& path, LasWriteOptions options)
    : path_(path), options_(std::move(options)) {
  if (!(options_.scale > 0.0) || !std::isfinite(options_.scale)) {
    throw FormatError(path_, 0,
                      "LAS scale must be a positive number, got " + std::to_string(options_.scale));
  }
  if (options_.system_identifier.size() > 31 || options_.generating_software.size() > 31) {
    throw FormatError(path_, 0, "LAS system identifier / generating software over 31 chars");
  }
  // A VLR payload is limited to 65535 bytes (u16 length) including the terminator.
  if (options_.wkt.size() + 1 > 65535) {
    throw FormatError(path_, 0,
                      "WKT of " + std::to_string(options_.wkt.size()) +
                          " bytes does not fit in a LAS VLR (65534 max)");
  }
  if (options_.offset && !options_.offset->allFinite()) {
    throw FormatError(path_, 0, "LAS offset is not finite");
  }
  summary_.scale = options_.scale;
  file_ = std::make_unique<AtomicFile>(path_);
  offset_to_points_ = kLasHeaderSize14;
  if (!options_.wkt.empty()) {
    offset_to_points_ += static_cast<uint32_t>(kVlrHeaderSize + options_.wkt.size() + 1);
  }
  std::string laszip;
  if (options_.laz_chunk_points > 0) {
    laszip = internal::LaszipVlrPayload(7, options_.laz_chunk_points);
    offset_to_points_ += static_cast<uint32_t>(kVlrHeaderSize + laszip.size());
  }
  // Placeholder header (counts are patched by Close()), then the CRS and LASzip records.
  WriteHeader();
  if (!options_.wkt.empty()) {
    std::string rec = WktRecord(options_.wkt);
    file_->stream().write(rec.data(), static_cast<std::streamsize>(rec.size()));
  }
  if (options_.laz_chunk_points > 0) {
    std::string rec;
    Put<uint16_t>(&rec, 0);  // reserved
    PutFixed(&rec, internal::kLaszipUserId, 16);
    Put<uint16_t>(&rec, internal::kLaszipRecordId);
    Put<uint16_t>(&rec, static_cast<uint16_t>(laszip.size()));
    PutFixed(&rec, "LASzip layered chunked", 32);
    rec += laszip;
    file_->stream().write(rec.data(), static_cast<std::streamsize>(rec.size()));
    laz_ = std::make_unique<internal::LazChunkWriter>(&file_->stream(), path_,
                                                      options_.laz_chunk_points, kPdrf7Length);
  }
}

LasWriter::~LasWriter() = default;

void LasWriter::Begin(const Eigen::Vector3d& first_min) {
  Eigen::Vector3d o = options_.offset ? *options_.offset : first_min.array().floor().matrix();
  // Offsets on a multiple of the scale keep every stored coordinate on the same lattice as the
  // offset itself, so merging files with the same scale never re-rounds.
  for (int k = 0; k < 3; ++k) o[k] = std::round(o[k] / options_.scale) * options_.scale;
  summary_.offset = o;
  started_ = true;
}

void LasWriter::Write(const std::vector<LasPoint>& points) {
  if (closed_) throw FormatError(path_, 0, "LasWriter::Write after Close");
  if (points.empty()) return;
  if (!started_) {
    Eigen::Vector3d lo = points[0].xyz;
    for (const LasPoint& p : points) lo = lo.cwiseMin(p.xyz);
    if (!lo.allFinite()) throw FormatError(path_, 0, "non-finite coordinate in first chunk");
    Begin(lo);
  }
  const size_t n = points.size();
  buffer_.resize(n * kPdrf7Length);
  const double inv = 1.0 / options_.scale;
  // Statistics are committed only once the whole chunk is valid, so a caller that catches an
  // error never closes a file whose header disagrees with its records. Records are encoded in
  // parallel; the first invalid point (lowest index) is the one reported.
  std::array<int32_t, 3> imin = imin_, imax = imax_;
  std::array<uint64_t, 15> by_return = summary_.points_by_return;
  bool seeded = summary_.point_count > 0;  // imin/imax hold real bounds
  size_t bad = n;
  std::string why;
#pragma omp parallel
  {
    std::array<int32_t, 3> lo, hi;
    lo.fill(std::numeric_limits<int32_t>::max());
    hi.fill(std::numeric_limits<int32_t>::min());
    std::array<uint64_t, 15> returns{};
    bool any = false;
#pragma omp for schedule(static)
    for (int64_t ii = 0; ii < static_cast<int64_t>(n); ++ii) {
      const size_t i = static_cast<size_t>(ii);
      std::array<int32_t, 3> q;
      const std::string err =
          EncodeRecord(points[i], summary_.offset, inv, &q, buffer_.data() + i * kPdrf7Length);
      if (!err.empty()) {
#pragma omp critical(las_write_error)
        if (i < bad) {
          bad = i;
          why = err;
        }
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], q[k]);
        hi[k] = std::max(hi[k], q[k]);
      }
      any = true;
      ++returns[points[i].return_number - 1];
    }
#pragma omp critical(las_write_stats)
    if (any) {
      for (int k = 0; k < 3; ++k) {
        imin[k] = seeded ? std::min(imin[k], lo[k]) : lo[k];
        imax[k] = seeded ? std::max(imax[k], hi[k]) : hi[k];
      }
      seeded = true;
      for (int r = 0; r < 15; ++r) by_return[r] += returns[r];
    }
  }
  if (bad < n) {
    throw FormatError(path_, 0, "point " + std::to_string(summary_.point_count + bad) + ": " + why);
  }
  if (laz_) {
    laz_->Add(buffer_);
  } else {
    file_->stream().write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  }
  if (!file_->stream()) {  // the file the user asked for, and why (ENOSPC: a full disk)
    throw FormatError(path_, 0,
                      std::string("write failed: ") + std::strerror(errno) +
                          " (disk full?); nothing was written under this name");
  }
  summary_.point_count += points.size();
  summary_.points_by_return = by_return;
  imin_ = imin;
  imax_ = imax;
}

void LasWriter::Write(const PointCloud& chunk) {
  chunk.CheckConsistent();
  const ScalarField* f_int = chunk.Find("intensity");
  const ScalarField* f_ret = chunk.Find("return_number");
  const ScalarField* f_nret = chunk.Find("number_of_returns");
  const ScalarField* f_cls = chunk.Find("classification");
  const ScalarField* f_flags = chunk.Find("classification_flags");
  const ScalarField* f_chan = chunk.Find("scanner_channel");
  const ScalarField* f_dir = chunk.Find("scan_direction");
  const ScalarField* f_edge = chunk.Find("edge_of_flight_line");
  const ScalarField* f_user = chunk.Find("user_data");
  const ScalarField* f_angle = chunk.Find("scan_angle_deg");
  const ScalarField* f_src = chunk.Find("point_source_id");
  const ScalarField* f_time = chunk.Find("gps_time");
  const ScalarField* f_rgb[3] = {chunk.Find("red"), chunk.Find("green"), chunk.Find("blue")};
  std::vector<LasPoint> pts;
  const uint64_t base = summary_.point_count;
  for (size_t begin = 0; begin < chunk.size(); begin += kCloudChunk) {
    size_t end = std::min(chunk.size(), begin + kCloudChunk);
    pts.assign(end - begin, LasPoint());
    // Converted in parallel; the lowest-index error is the one reported.
    size_t bad = end;
    std::string why;
#pragma omp parallel for schedule(static)
    for (int64_t ii = static_cast<int64_t>(begin); ii < static_cast<int64_t>(end); ++ii) {
      const size_t i = static_cast<size_t>(ii);
      LasPoint& p = pts[i - begin];
      try {
        p.xyz = chunk.xyz[i];
        p.intensity = uint16_t(IntField(f_int, i, 0, 65535, 0, path_, base));
        p.return_number = uint8_t(IntField(f_ret, i, 1, 15, 1, path_, base));
        p.number_of_returns = uint8_t(IntField(f_nret, i, 1, 15, 1, path_, base));
        p.classification = uint8_t(IntField(f_cls, i, 0, 255, 0, path_, base));
        p.classification_flags = uint8_t(IntField(f_flags, i, 0, 15, 0, path_, base));
        p.scanner_channel = uint8_t(IntField(f_chan, i, 0, 3, 0, path_, base));
        p.scan_direction = IntField(f_dir, i, 0, 1, 0, path_, base) != 0;
        p.edge_of_flight_line = IntField(f_edge, i, 0, 1, 0, path_, base) != 0;
        p.user_data = uint8_t(IntField(f_user, i, 0, 255, 0, path_, base));
        if (f_angle != nullptr) {
          double units = f_angle->values[i] / 0.006;  // R15: scan angle in 0.006 degree steps
          if (!(std::fabs(units) <= 30000.5)) {
            throw FormatError(
                path_, 0,
                "scan_angle_deg of point " + std::to_string(base + i) + " is beyond +-180 degrees");
          }
          p.scan_angle = int16_t(std::llround(units));
        }
        p.point_source_id = uint16_t(IntField(f_src, i, 0, 65535, 0, path_, base));
        if (f_time != nullptr) p.gps_time = f_time->values[i];
        uint16_t* rgb[3] = {&p.red, &p.green, &p.blue};
        for (int k = 0; k < 3; ++k) {
          if (f_rgb[k] == nullptr) continue;
          // R15 asks for colour normalised to 16 bit; 8-bit sources map 255 onto 65535.
          bool eight_bit = f_rgb[k]->type == ScalarType::kUInt8;
          long long v = IntField(f_rgb[k], i, 0, eight_bit ? 255 : 65535, 0, path_, base);
          *rgb[k] = uint16_t(eight_bit ? v * 257 : v);
        }
      } catch (const FormatError& e) {
#pragma omp critical(las_convert_error)
        if (i < bad) {
          bad = i;
          why = e.message();
        }
      }
    }
    if (bad < end) throw FormatError(path_, 0, why);
    Write(pts);
  }
}

void LasWriter::WriteHeader() {
  std::string h;
  h.reserve(kLasHeaderSize14);
  h += "LASF";
  Put<uint16_t>(&h, options_.file_source_id);
  // Bit 4: the CRS (if any) is WKT, mandatory for PDRF 6-10. Bit 0: GPS time type.
  uint16_t encoding = 1u << 4;
  if (options_.time_type == LasTimeType::kAdjustedStandardGpsTime) encoding |= 1u;
  Put<uint16_t>(&h, encoding);
  h.append(16, '\0');  // project GUID: unassigned
  Put<uint8_t>(&h, 1);
  Put<uint8_t>(&h, 4);
  PutFixed(&h, options_.system_identifier, 32);
  PutFixed(&h, options_.generating_software, 32);
  Put<uint16_t>(&h, options_.creation_day_of_year);
  Put<uint16_t>(&h, options_.creation_year);
  Put<uint16_t>(&h, kLasHeaderSize14);
  Put<uint32_t>(&h, offset_to_points_);
  Put<uint32_t>(&h, (options_.wkt.empty() ? 0 : 1) + (options_.laz_chunk_points > 0 ? 1 : 0));
  // Bit 7 of the point format marks LASzip-compressed point data.
  Put<uint8_t>(&h, options_.laz_chunk_points > 0 ? 0x80 | 7 : 7);
  Put<uint16_t>(&h, kPdrf7Length);
  // R15: the legacy point counts must be zero for PDRF 6-10; readers use the 64-bit ones.
  Put<uint32_t>(&h, 0);
  for (int i = 0; i < 5; ++i) Put<uint32_t>(&h, 0);
  for (int k = 0; k < 3; ++k) Put<double>(&h, summary_.scale);
  for (int k = 0; k < 3; ++k) Put<double>(&h, summary_.offset[k]);
  for (int k = 0; k < 3; ++k) {
    Put<double>(&h, summary_.max[k]);
    Put<double>(&h, summary_.min[k]);
  }
  Put<uint64_t>(&h, 0);  // start of waveform data: none
  Put<uint64_t>(&h, 0);  // start of first EVLR: none
  Put<uint32_t>(&h, 0);  // number of EVLRs
  Put<uint64_t>(&h, summary_.point_count);
  for (uint64_t n : summary_.points_by_return) Put<uint64_t>(&h, n);
  std::ofstream& out = file_->stream();
  out.seekp(0);
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  if (!out)
    throw FormatError(path_, 0, std::string("cannot write LAS header: ") + std::strerror(errno));
}

LasSummary LasWriter::Close() {
  if (closed_) throw FormatError(path_, 0, "LasWriter::Close called twice");
  closed_ = true;
  if (summary_.point_count > 0) {
    for (int k = 0; k < 3; ++k) {
      // The same expression a reader evaluates, so the header bounds equal the data exactly.
      summary_.min[k] = imin_[k] * summary_.scale + summary_.offset[k];
      summary_.max[k] = imax_[k] * summary_.scale + summary_.offset[k];
    }
  } else if (options_.offset) {
    Begin(*options_.offset);
  }
  if (laz_) laz_->Finish();
  WriteHeader();
  file_->stream().seekp(0, std::ios::end);
  file_->Commit();
  return summary_;
}

LasSummary WriteLas(const std::string& path, const PointCloud& cloud,
                    const LasWriteOptions& options) {
  LasWriter writer(path, options);
  writer.Write(cloud);
  return writer.Close();
}

}  // namespace hm::formats
