// LAZ file level: LASzip VLR, chunk table, parallel chunk compression (see laz_file.h).
#include "formats/laz.h"

#include <omp.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "formats/error.h"
#include "formats/las_internal.h"
#include "formats/laz_chunk.h"
#include "formats/laz_file.h"

namespace hm::formats {
namespace internal {
namespace {

constexpr uint16_t kCompressorLayeredChunked = 3;  // LASzip compressor for PDRF 6-10
constexpr uint16_t kItemPoint14 = 10, kItemRgb14 = 11;
constexpr uint16_t kItemVersion3 = 3;
constexpr uint32_t kVariableChunks = 0xFFFFFFFFu;
// The most points a chunk can hold per compressed byte beyond its raw first point. Every such
// point codes at least three symbols in the channel/returns/XY layer: the "changed values"
// symbol of a 128-symbol model and the k of dx and of dy (33-symbol models), with k = 0 a bit.
// The models' counts never fall below 1 per symbol and are halved beyond 2^15 (symbols) and
// 2^13 (bits), so the likeliest symbol costs at least -log2(1 - 127/2^15) = 0.0056 bits, the
// k's 0.0014 each, a bit 0.00017: at least 0.0088 bits a point, at most ~910 points a byte.
// Checked against the file before anything is allocated for the points, so a header that
// declares billions of points in a small file is refused instead of exhausting memory.
constexpr uint64_t kMaxPointsPerChunkByte = 1024;

// LASzip's compressor and item names (LAZ specification 1.4, "LASzip VLR"), for the messages.
std::string CompressorName(uint16_t c) {
  switch (c) {
    case 0:
      return "0 (none)";
    case 1:
      return "1 (pointwise, LAS 1.0-1.3 point formats 0-5)";
    case 2:
      return "2 (pointwise chunked, LAS 1.0-1.3 point formats 0-5)";
    default:
      return std::to_string(c) + " (unknown)";
  }
}
std::string ItemName(uint16_t type) {
  static const char* const kNames[] = {"BYTE",
                                       "SHORT",
                                       "INT",
                                       "LONG",
                                       "FLOAT",
                                       "DOUBLE",
                                       "POINT10",
                                       "GPSTIME11",
                                       "RGB12",
                                       "WAVEPACKET13",
                                       "POINT14",
                                       "RGB14",
                                       "RGBNIR14 (NIR)",
                                       "WAVEPACKET14 (waveform)",
                                       "BYTE14 (extra bytes)"};
  return type < sizeof(kNames) / sizeof(kNames[0]) ? kNames[type] : "unknown";
}

size_t BatchChunks() { return 2 * static_cast<size_t>(std::max(1, omp_get_max_threads())); }

}  // namespace

std::string LaszipVlrPayload(int point_format, uint32_t chunk_points) {
  std::string v;
  Put<uint16_t>(&v, kCompressorLayeredChunked);
  Put<uint16_t>(&v, 0);  // coder: arithmetic
  // The LASzip version the layout follows (3.4 r3, the one that defined these items).
  Put<uint8_t>(&v, 3);
  Put<uint8_t>(&v, 4);
  Put<uint16_t>(&v, 3);
  Put<uint32_t>(&v, 0);  // options
  Put<uint32_t>(&v, chunk_points);
  Put<int64_t>(&v, -1);  // number of special EVLRs: none
  Put<int64_t>(&v, -1);  // offset of special EVLRs: none
  const bool rgb = point_format == 7;
  Put<uint16_t>(&v, rgb ? 2 : 1);
  Put<uint16_t>(&v, kItemPoint14);
  Put<uint16_t>(&v, static_cast<uint16_t>(laz::kPoint14Size));
  Put<uint16_t>(&v, kItemVersion3);
  if (rgb) {
    Put<uint16_t>(&v, kItemRgb14);
    Put<uint16_t>(&v, static_cast<uint16_t>(laz::kRgb14Size));
    Put<uint16_t>(&v, kItemVersion3);
  }
  return v;
}

LaszipInfo ParseLaszipVlr(const std::string& p, int point_format, uint16_t record_length,
                          const std::string& path) {
  auto fail = [&](const std::string& why) { throw FormatError(path, 0, "LASzip VLR: " + why); };
  if (p.size() < 34) fail("shorter than its 34 fixed bytes");
  const uint16_t compressor = Get<uint16_t>(p.data());
  const uint16_t coder = Get<uint16_t>(p.data() + 2);
  if (compressor != kCompressorLayeredChunked) {
    fail("unsupported compressor version " + CompressorName(compressor) + " for point format " +
         std::to_string(point_format) +
         "; only compressor 3 (layered chunked) for point formats 6 and 7 is supported: "
         "decompress the file first (laszip, PDAL) or write it as LAZ of point format 6/7");
  }
  if (coder != 0) fail("unsupported coder " + std::to_string(coder) + " (supported: 0)");
  LaszipInfo info;
  info.chunk_points = Get<uint32_t>(p.data() + 12);
  if (info.chunk_points == kVariableChunks || info.chunk_points == 0) {
    fail("variable-size chunks are not supported");
  }
  const uint16_t items = Get<uint16_t>(p.data() + 32);
  if (p.size() < 34 + 6 * size_t(items)) fail("item list runs past the record");
  std::string list;
  for (uint16_t i = 0; i < items; ++i) {
    const char* it = p.data() + 34 + 6 * i;
    const uint16_t type = Get<uint16_t>(it), size = Get<uint16_t>(it + 2);
    const uint16_t version = Get<uint16_t>(it + 4);
    list += (i ? ", " : "") + ItemName(type) + " " + std::to_string(type) + "/" +
            std::to_string(size) + "/v" + std::to_string(version);
    info.record_size += size;
  }
  if (point_format != 6 && point_format != 7) {
    fail("LAZ of point format " + std::to_string(point_format) +
         (point_format == 8  ? " (RGB + NIR)"
          : point_format > 8 ? " (waveform)"
                             : "") +
         " is not supported, only of formats 6 and 7 (items " + list + ")");
  }
  const std::string want =
      point_format == 7 ? "POINT14 10/30/v3, RGB14 11/6/v3" : "POINT14 10/30/v3";
  if (list != want) {
    fail("items (type/size/version) " + list + " for point format " + std::to_string(point_format) +
         " are not supported (supported: " + want + "; no extra bytes)");
  }
  if (info.record_size != record_length) {
    fail("items total " + std::to_string(info.record_size) + " bytes, the header's records " +
         std::to_string(record_length));
  }
  return info;
}

// --- writing -------------------------------------------------------------------------------

LazChunkWriter::LazChunkWriter(std::ofstream* out, const std::string& path, uint32_t chunk_points,
                               size_t record_size)
    : out_(out),
      path_(path),
      chunk_points_(chunk_points),
      record_size_(record_size),
      batch_chunks_(BatchChunks()) {
  table_offset_pos_ = static_cast<uint64_t>(out_->tellp());
  std::string placeholder;
  Put<int64_t>(&placeholder, -1);
  out_->write(placeholder.data(), 8);
}

void LazChunkWriter::Add(const std::string& records) {
  pending_ += records;
  if (pending_.size() >= batch_chunks_ * chunk_points_ * record_size_) Flush(false);
}

void LazChunkWriter::Flush(bool all) {
  const size_t chunk_size = size_t(chunk_points_) * record_size_;
  size_t chunks = pending_.size() / chunk_size;
  if (all && pending_.size() % chunk_size != 0) ++chunks;
  std::vector<std::string> out(chunks);
  const auto* data = reinterpret_cast<const uint8_t*>(pending_.data());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < static_cast<long>(chunks); ++i) {
    const size_t begin = size_t(i) * chunk_size;
    const size_t n = std::min(chunk_size, pending_.size() - begin) / record_size_;
    laz::EncodeChunk(data + begin, n, record_size_, &out[size_t(i)]);
  }
  for (const std::string& c : out) {
    out_->write(c.data(), static_cast<std::streamsize>(c.size()));
    chunk_bytes_.push_back(static_cast<uint32_t>(c.size()));
  }
  pending_.erase(0, std::min(pending_.size(), chunks * chunk_size));
  if (!*out_) {  // the file the user asked for, and why (ENOSPC: a full disk)
    throw FormatError(path_, 0,
                      std::string("write failed: ") + std::strerror(errno) +
                          " (disk full?); nothing was written under this name");
  }
}

void LazChunkWriter::Finish() {
  Flush(true);
  const uint64_t table_pos = static_cast<uint64_t>(out_->tellp());
  std::string t;
  Put<uint32_t>(&t, 0);  // chunk table version
  Put<uint32_t>(&t, static_cast<uint32_t>(chunk_bytes_.size()));
  if (!chunk_bytes_.empty()) {
    laz::Encoder enc;
    laz::IntegerCoder ic(32, 2);
    for (size_t i = 0; i < chunk_bytes_.size(); ++i) {
      ic.Compress(enc, i ? int32_t(chunk_bytes_[i - 1]) : 0, int32_t(chunk_bytes_[i]), 1);
    }
    enc.Done();
    t += enc.bytes();
  }
  out_->write(t.data(), static_cast<std::streamsize>(t.size()));
  out_->seekp(static_cast<std::streamoff>(table_offset_pos_));
  std::string off;
  Put<int64_t>(&off, static_cast<int64_t>(table_pos));
  out_->write(off.data(), 8);
  out_->seekp(0, std::ios::end);
  if (!*out_) {  // the file the user asked for, and why (ENOSPC: a full disk)
    throw FormatError(path_, 0,
                      std::string("write failed: ") + std::strerror(errno) +
                          " (disk full?); nothing was written under this name");
  }
}

// --- reading -------------------------------------------------------------------------------

LazChunkReader::LazChunkReader(const std::string& path, uint64_t offset_to_points,
                               uint64_t point_count, const LaszipInfo& info)
    : path_(path),
      in_(path, std::ios::binary),
      info_(info),
      point_count_(point_count),
      batch_chunks_(BatchChunks()) {
  auto fail = [&](const std::string& why) { throw FormatError(path_, 0, why); };
  if (!in_) fail("cannot open LAZ file");
  in_.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in_.tellg());
  if (offset_to_points + 8 > size) fail("truncated: no chunk table offset at the point data");
  std::vector<char> b(8);
  in_.seekg(static_cast<std::streamoff>(offset_to_points));
  in_.read(b.data(), 8);
  const int64_t table = Get<int64_t>(b.data());
  const uint64_t first = offset_to_points + 8;
  if (table < static_cast<int64_t>(first) || uint64_t(table) + 8 > size) {
    fail("wrong chunk table: its offset " + std::to_string(table) + " is outside " +
         std::to_string(first) + ".." + std::to_string(size) + " (truncated file?)");
  }
  b.resize(size - uint64_t(table));
  in_.seekg(table);
  in_.read(b.data(), static_cast<std::streamsize>(b.size()));
  if (!in_) fail("read error in the chunk table");
  const uint32_t version = Get<uint32_t>(b.data()), chunks = Get<uint32_t>(b.data() + 4);
  if (version != 0) fail("wrong chunk table: version " + std::to_string(version) + ", not 0");
  // Not (count + size - 1) / size: that wraps for a count near 2^64 and expects 0 chunks.
  const uint64_t expected =
      point_count / info.chunk_points + (point_count % info.chunk_points != 0 ? 1 : 0);
  if (chunks != expected) {
    fail("wrong chunk table: " + std::to_string(chunks) + " chunks for " +
         std::to_string(point_count) + " points in chunks of " + std::to_string(info.chunk_points) +
         " (expected " + std::to_string(expected) + ")");
  }
  // Each chunk holds at least its first record raw: more chunks than that would fit are a lie
  // (and would make offsets_ large before the table's decoding fails).
  if (uint64_t(chunks) * info.record_size > uint64_t(table) - first) {
    fail("wrong chunk table: " + std::to_string(chunks) + " chunks of at least " +
         std::to_string(info.record_size) + " bytes cannot fit in the " +
         std::to_string(uint64_t(table) - first) + " bytes of point data");
  }
  offsets_.push_back(first);
  if (chunks == 0) return;
  try {
    const auto* p = reinterpret_cast<const uint8_t*>(b.data());
    laz::Decoder dec(p + 8, p + b.size());
    laz::IntegerCoder ic(32, 2);
    uint32_t prev = 0;
    for (uint32_t i = 0; i < chunks; ++i) {
      prev = static_cast<uint32_t>(ic.Decompress(dec, int32_t(prev), 1));
      offsets_.push_back(offsets_.back() + prev);
      if (offsets_.back() > uint64_t(table)) {
        fail("wrong chunk table: chunk " + std::to_string(i) + " ends at byte " +
             std::to_string(offsets_.back()) + ", past the chunk table at " +
             std::to_string(table));
      }
    }
  } catch (const laz::CorruptData& e) {
    fail(std::string("wrong chunk table: ") + e.what());
  }
  for (uint32_t i = 0; i < chunks; ++i) {
    const uint64_t p0 = uint64_t(i) * info.chunk_points;
    const uint64_t n = std::min<uint64_t>(info.chunk_points, point_count - p0);
    const uint64_t bytes = offsets_[i + 1] - offsets_[i];
    if (n > 1 + bytes * kMaxPointsPerChunkByte) {
      fail("the header declares " + std::to_string(point_count) + " points, but LAZ chunk " +
           std::to_string(i) + " would hold " + std::to_string(n) + " of them in " +
           std::to_string(bytes) + " bytes (at most " +
           std::to_string(1 + bytes * kMaxPointsPerChunkByte) +
           " fit; a wrong point count or chunk size?)");
    }
  }
}

uint64_t LazChunkReader::Next(std::vector<char>* records) {
  const size_t chunks = offsets_.size() - 1;
  if (next_chunk_ >= chunks) return 0;
  const size_t end = std::min(chunks, next_chunk_ + batch_chunks_);
  const uint64_t first_point = uint64_t(next_chunk_) * info_.chunk_points;
  const uint64_t points =
      std::min<uint64_t>(point_count_, uint64_t(end) * info_.chunk_points) - first_point;
  std::vector<char> bytes(offsets_[end] - offsets_[next_chunk_]);
  in_.seekg(static_cast<std::streamoff>(offsets_[next_chunk_]));
  in_.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!in_) throw FormatError(path_, 0, "read error in the point data");
  records->resize(points * info_.record_size);
  std::vector<std::string> errors(end - next_chunk_);
  const size_t base = next_chunk_;
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < static_cast<long>(end - base); ++k) {
    const size_t i = base + size_t(k);
    const uint64_t p0 = uint64_t(i) * info_.chunk_points;
    const uint64_t n = std::min<uint64_t>(info_.chunk_points, point_count_ - p0);
    try {
      laz::DecodeChunk(
          reinterpret_cast<const uint8_t*>(bytes.data()) + (offsets_[i] - offsets_[base]),
          offsets_[i + 1] - offsets_[i], n, info_.record_size,
          reinterpret_cast<uint8_t*>(records->data()) + (p0 - first_point) * info_.record_size);
    } catch (const laz::CorruptData& e) {
      errors[size_t(k)] = "LAZ chunk " + std::to_string(i) + " (points " + std::to_string(p0) +
                          ".." + std::to_string(p0 + n - 1) +
                          ") is truncated or corrupt: " + e.what();
    }
  }
  for (const std::string& e : errors) {
    if (!e.empty()) throw FormatError(path_, 0, e);
  }
  next_chunk_ = end;
  return points;
}

}  // namespace internal

LasSummary WriteLaz(const std::string& path, const PointCloud& cloud, LasWriteOptions options,
                    uint32_t chunk_points) {
  if (chunk_points == 0) throw FormatError(path, 0, "LAZ chunk size must be at least 1 point");
  options.laz_chunk_points = chunk_points;
  return WriteLas(path, cloud, options);
}

LasData ReadLaz(const std::string& path) {
  if (!ReadLasHeader(path).laz) {
    throw FormatError(path, 0, "not a LAZ file: the point data is not LASzip-compressed");
  }
  return ReadLas(path);
}

}  // namespace hm::formats
