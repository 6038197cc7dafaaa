// ASPRS LAS 1.4 (R15): a streamed writer of point data record format 7 and a reader of formats
// 0-3 and 6-8, both also for LAZ (LASzip-compressed formats 6-7, see formats/laz.h). The layout
// and the rules we follow are in docs/las-format.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formats/point_cloud.h"

namespace hm::formats {

class AtomicFile;
namespace internal {
class LazChunkWriter;
}

// How the GPS time of each point is to be read (global encoding bit 0).
enum class LasTimeType {
  kGpsWeekTime,              // seconds into the GPS week (bit 0 clear); also for a local clock
  kAdjustedStandardGpsTime,  // GPS seconds since 1980-01-06 minus 1e9 (bit 0 set)
};

struct LasWriteOptions {
  double scale = 0.001;  // metres per integer step, the same on x, y and z; > 0
  // Subtracted before quantization; rounded to a multiple of `scale` by the writer. When
  // absent, the first chunk's minimum corner floored to a whole metre is used.
  std::optional<Eigen::Vector3d> offset;
  // OGC WKT (2001 CT dialect or WKT2) of the coordinate system. Empty = a local frame: no CRS
  // record is written (the file says nothing about where it is).
  std::string wkt;
  LasTimeType time_type = LasTimeType::kGpsWeekTime;
  uint16_t file_source_id = 0;                  // e.g. the session number; 0 = unassigned
  std::string system_identifier = "hybridmap";  // max 31 characters (stored in 32 bytes)
  std::string generating_software = "hybridmap";
  uint16_t creation_day_of_year = 0;  // 1..366; 0 with year 0 = unknown
  uint16_t creation_year = 0;         // four digits, e.g. 2026
  // > 0: write LAZ (LASzip layered chunked compression) in chunks of this many points, each
  // compressed on its own (in parallel); 0: plain LAS.
  uint32_t laz_chunk_points = 0;
};

// One PDRF 7 record before quantization. Fields follow R15 table "Point Data Record Format 6"
// plus the RGB of format 7.
struct LasPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // metres, in the file's frame (with offset)
  uint16_t intensity = 0;
  uint8_t return_number = 1;         // 1..15
  uint8_t number_of_returns = 1;     // 1..15
  uint8_t classification_flags = 0;  // bit 0 synthetic, 1 key-point, 2 withheld, 3 overlap
  uint8_t scanner_channel = 0;       // 0..3
  bool scan_direction = false;       // true = positive scan direction
  bool edge_of_flight_line = false;
  uint8_t classification = 0;  // ASPRS class (0 = never classified, 1 = unclassified)
  uint8_t user_data = 0;
  int16_t scan_angle = 0;                 // units of 0.006 degrees, -30000..30000
  uint16_t point_source_id = 0;           // our scan or frame id
  double gps_time = 0.0;                  // seconds, per LasWriteOptions::time_type
  uint16_t red = 0, green = 0, blue = 0;  // 16-bit colour (8-bit values are scaled by 257)
};

// What Close() reports; also what the header says.
struct LasSummary {
  uint64_t point_count = 0;
  std::array<uint64_t, 15> points_by_return{};  // [i] = points with return number i + 1
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double scale = 0.0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // exact bounds of the stored coordinates
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

// Streams PDRF 7 points to a LAS 1.4 file through AtomicFile: memory stays bounded by the
// chunk the caller passes. The header is written with placeholder counts and patched by
// Close(); without Close() (an exception, an early return) the temporary file is removed and
// nothing appears under `path`.
class LasWriter {
 public:
  // Throws FormatError for bad options (scale <= 0, over-long identifiers or WKT).
  LasWriter(const std::string& path, LasWriteOptions options);
  ~LasWriter();
  LasWriter(const LasWriter&) = delete;
  LasWriter& operator=(const LasWriter&) = delete;

  // Throws FormatError (naming the file and the point) for a coordinate that does not fit in
  // int32 after offset and scale, or an out-of-range return number / channel / scan angle.
  void Write(const std::vector<LasPoint>& points);
  // Converts a PointCloud chunk: fields with the LAS names below are used when present
  // (intensity, return_number, number_of_returns, classification, classification_flags,
  // scanner_channel, scan_direction, edge_of_flight_line, user_data, scan_angle_deg,
  // point_source_id, gps_time, red, green, blue); other fields are ignored. uint8 colour
  // fields are scaled to 16 bit (x257). Integer values out of their field's range are errors.
  void Write(const PointCloud& chunk);
  // Patches the header and renames the file into place. Call exactly once.
  LasSummary Close();

  const std::string& path() const { return path_; }

 private:
  void Begin(const Eigen::Vector3d& first_min);
  void WriteHeader();

  std::string path_;
  LasWriteOptions options_;
  std::unique_ptr<AtomicFile> file_;
  bool started_ = false;
  bool closed_ = false;
  uint32_t offset_to_points_ = 0;
  LasSummary summary_;
  std::array<int32_t, 3> imin_{}, imax_{};
  std::string buffer_;                             // one chunk of encoded records, reused
  std::unique_ptr<internal::LazChunkWriter> laz_;  // set when writing LAZ
};

// Convenience: writes a whole cloud in one call (chunked internally).
LasSummary WriteLas(const std::string& path, const PointCloud& cloud,
                    const LasWriteOptions& options);

struct LasVlr {
  std::string user_id;
  uint16_t record_id = 0;
  std::string description;
  std::string data;
  bool extended = false;  // an EVLR (after the points) rather than a VLR
};

struct LasHeader {
  int version_major = 0, version_minor = 0;
  uint16_t file_source_id = 0;
  uint16_t global_encoding = 0;
  std::string system_identifier, generating_software;
  uint16_t creation_day_of_year = 0, creation_year = 0;
  uint16_t header_size = 0;
  uint32_t offset_to_points = 0;
  int point_format = 0;
  uint16_t record_length = 0;
  uint32_t legacy_point_count = 0;
  std::array<uint32_t, 5> legacy_points_by_return{};
  uint64_t point_count = 0;  // the 64-bit count for 1.4, the legacy one before
  std::array<uint64_t, 15> points_by_return{};
  Eigen::Vector3d scale = Eigen::Vector3d::Zero(), offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  std::vector<LasVlr> vlrs;       // VLRs then EVLRs, in file order
  std::string wkt;                // from the LASF_Projection/2112 record; empty when none
  int wkt_record_count = 0;       // how many such records the file has (one is valid)
  bool laz = false;               // point data LASzip-compressed (point format byte bit 7)
  uint32_t laz_chunk_points = 0;  // points per LAZ chunk (from the LASzip VLR)
};

struct LasData {
  LasHeader header;
  // xyz as float64 in the file's frame; fields: intensity, return_number, number_of_returns,
  // classification, classification_flags, scan_direction, edge_of_flight_line, user_data,
  // scan_angle_deg, point_source_id; scanner_channel (PDRF >= 6); gps_time (PDRF 1, 3, 6+);
  // red, green, blue as uint16 (PDRF 2, 3, 7, 8); nir (PDRF 8).
  PointCloud cloud;
};

// Throws FormatError naming the file for a bad signature, an unsupported version or point
// format, a record length below the format's, a truncated header, VLR or point block. LAZ
// files are read too (formats/laz.h lists what is supported and what is refused).
LasHeader ReadLasHeader(const std::string& path);
LasData ReadLas(const std::string& path);

}  // namespace hm::formats
