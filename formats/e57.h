// ASTM E2807 (E57) 3D imaging files: a reader of every data3D point cloud in a file and a
// streamed writer of cartesian scans. Written from the standard; the layout and what we
// support are in docs/e57-format.md. The XML section is parsed with pugixml (kept out of this
// header).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formats/point_cloud.h"

namespace hm::formats {

class AtomicFile;

struct E57Header {
  uint32_t version_major = 0, version_minor = 0;
  uint64_t file_physical_length = 0;  // bytes, as the header says (checked against the file)
  uint64_t xml_physical_offset = 0;
  uint64_t xml_logical_length = 0;
  uint64_t page_size = 0;  // 1024 (the only size the standard allows)
};

struct E57ScanInfo {
  std::string guid, name, description;
  std::string sensor_vendor, sensor_model, sensor_serial;
  Eigen::Isometry3d file_from_scan = Eigen::Isometry3d::Identity();  // pose (identity if none)
  uint64_t record_count = 0;  // records in the file, valid or not
  size_t first_point = 0;     // index of the scan's first kept point in E57Data::cloud
  size_t point_count = 0;     // kept points (the invalid-state fields drop the others)
  bool spherical = false;     // coordinates were spherical (converted to cartesian)
  bool has_intensity = false, has_color = false, has_time = false, has_row_column = false;
  std::vector<std::string> fields;  // prototype field names in bytestream order
};

struct E57Data {
  E57Header header;
  std::string guid;
  std::string coordinate_metadata;          // usually a CRS in WKT; empty when absent
  std::optional<double> creation_gps_time;  // creationDateTime [GPS seconds]
  std::vector<E57ScanInfo> scans;
  size_t images2d = 0;  // images2D entries (not read)
  // What a caller should log once (e.g. "3 images2D ignored").
  std::vector<std::string> notes;
  // Every kept point of every scan, its pose applied (the file's frame), float64; fields:
  // scan_index (uint16, 0-based data3D order); when any scan has them: intensity (float32,
  // normalized to 0..1 by intensityLimits), red, green, blue (uint16 0..65535, normalized by
  // colorLimits), time (float64 seconds: acquisitionStart + timeStamp), row_index and
  // column_index (int32, -1 where a scan has none). Invalid intensity / colour / time
  // (is*Invalid = 1) read as 0.
  PointCloud cloud;
};

// Reads the whole file. Throws FormatError naming the file and the page, XML line, element
// or packet for: a bad signature, version or page size; a length that disagrees with the file;
// a page whose CRC-32C does not match; malformed XML; a file without data3D; a scan whose
// prototype lacks coordinates or has an unsupported type (String, nested Structure) or codec;
// a bad binary section or packet header; data that ends before recordCount records.
E57Data ReadE57(const std::string& path);
// Reads and checks the header, XML and each scan's binary section header, not the points
// (cloud stays empty, point_count = 0): what ingest checks of a TLS reference.
E57Data ReadE57Info(const std::string& path);

struct E57WriteOptions {
  // Step of the ScaledInteger coordinates [m]; > 0 (the caller's config holds its default).
  double resolution_m = 0.0;
  std::string guid;                 // the file's guid; empty = a random UUID
  std::string coordinate_metadata;  // WKT of the CRS; empty = a local frame (element omitted)
  std::optional<double> creation_gps_time;  // GPS seconds; absent = the current time
  std::string library_version = "hybridmap";
};

// One scan to write: points in the scan's own frame, `file_from_scan` its pose.
struct E57ScanData {
  std::string guid;  // empty = a random UUID
  std::string name, description;
  std::string sensor_vendor, sensor_model, sensor_serial, sensor_software;
  Eigen::Isometry3d file_from_scan = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> xyz;         // finite [m]
  std::vector<float> intensity;             // 0..1; empty = no intensity
  std::vector<std::array<uint8_t, 3>> rgb;  // empty = no colour
  std::vector<double> time;                 // [s]; empty = no time
};

// Streams scans to an E57 file through AtomicFile: each AddScan encodes and writes one
// data3D's binary section; Close writes the XML and the header and renames the file into
// place. Without Close nothing appears under `path`.
class E57Writer {
 public:
  // Throws FormatError for resolution_m <= 0.
  E57Writer(const std::string& path, E57WriteOptions options);
  ~E57Writer();
  E57Writer(const E57Writer&) = delete;
  E57Writer& operator=(const E57Writer&) = delete;

  // Throws FormatError (file, scan, point) for field sizes that differ from xyz, a
  // non-finite coordinate, one whose integer at resolution_m overflows int64, or a non-unit
  // rotation.
  void AddScan(const E57ScanData& scan);
  // Returns the file's physical length [bytes].
  uint64_t Close();

 private:
  struct State;
  std::string path_;
  E57WriteOptions options_;
  std::unique_ptr<State> state_;
};

// A random RFC 4122 version-4 UUID in braces, as E57 writers use for guids.
std::string RandomGuid();
// The same form from two given 64-bit words (reproducible files, e.g. the simulator's).
std::string GuidFromBits(uint64_t a, uint64_t b);
// E57's dateTimeValue is GPS time: Unix time + the epoch difference + 18 leap seconds (valid
// for times since 2017).
double GpsTimeFromUnix(double unix_s);

}  // namespace hm::formats
