// The file level of LAZ, shared by the LAS writer (las.cpp) and reader (las_reader.cpp): the
// LASzip VLR, the chunk table, and chunks compressed / decompressed in parallel. Internal to
// formats/; the public entry points are in formats/laz.h.
//
// Layout (LASzip, compressor 3 "layered chunked"): the public header's point format has bit 7
// set; a VLR "laszip encoded"/22204 describes the items; the point data starts with the i64
// offset of the chunk table, then the chunks back to back; the chunk table (u32 version 0,
// u32 chunk count, then each chunk's byte count arithmetic-coded as differences) follows them.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace hm::formats::internal {

constexpr const char* kLaszipUserId = "laszip encoded";
constexpr uint16_t kLaszipRecordId = 22204;

// The LASzip VLR payload for PDRF 6 (POINT14) or 7 (POINT14 + RGB14), fixed-size chunks.
std::string LaszipVlrPayload(int point_format, uint32_t chunk_points);

// What a LASzip VLR says, once checked against what we can decode. Throws FormatError naming
// `path` for another compressor (e.g. 2, LAS 1.0-1.3 point formats), coder, item set or
// version, or variable-size chunks.
struct LaszipInfo {
  uint32_t chunk_points = 0;
  size_t record_size = 0;  // bytes of one decompressed record
};
LaszipInfo ParseLaszipVlr(const std::string& payload, int point_format, uint16_t record_length,
                          const std::string& path);

// Collects raw PDRF 6/7 records, compresses them chunk by chunk (OpenMP, in batches) and writes
// the chunks in order to `out`, which must be positioned at the start of the point data.
class LazChunkWriter {
 public:
  LazChunkWriter(std::ofstream* out, const std::string& path, uint32_t chunk_points,
                 size_t record_size);
  void Add(const std::string& records);
  // Writes the remaining points, the chunk table, and patches its offset. Call once.
  void Finish();

 private:
  void Flush(bool all);

  std::ofstream* out_;
  std::string path_;
  uint32_t chunk_points_;
  size_t record_size_;
  uint64_t table_offset_pos_;  // where the i64 chunk table offset goes
  std::string pending_;        // records not yet compressed
  size_t batch_chunks_;        // chunks compressed per parallel batch
  std::vector<uint32_t> chunk_bytes_;
};

// Reads the chunk table and decompresses the chunks of a LAZ file, a batch at a time.
class LazChunkReader {
 public:
  LazChunkReader(const std::string& path, uint64_t offset_to_points, uint64_t point_count,
                 const LaszipInfo& info);
  // Decompresses the next chunks into `records` (count * record_size bytes); returns how many
  // points it holds, 0 at the end. Throws FormatError naming the file and the chunk.
  uint64_t Next(std::vector<char>* records);

 private:
  std::string path_;
  std::ifstream in_;
  LaszipInfo info_;
  uint64_t point_count_;
  std::vector<uint64_t> offsets_;  // chunk i spans [offsets_[i], offsets_[i + 1])
  size_t next_chunk_ = 0;
  size_t batch_chunks_;
};

}  // namespace hm::formats::internal
