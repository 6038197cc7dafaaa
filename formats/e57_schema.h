// What the E57 reader takes from the XML section (formats/e57_xml.cpp): per data3D its pose,
// limits and the prototype's fields in bytestream order. Internal to formats/e57*.cpp.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formats/e57.h"

namespace hm::formats::e57 {

struct FieldDesc {
  enum class Kind { kFloat, kInteger, kScaledInteger };
  std::string name;  // element name, with its prefix for extensions ("nor:normalX")
  Kind kind = Kind::kFloat;
  bool single = false;  // Float precision="single" (4 bytes) rather than double (8)
  int64_t min = std::numeric_limits<int64_t>::min();  // Integer/ScaledInteger raw range
  int64_t max = std::numeric_limits<int64_t>::max();
  double scale = 1.0, offset = 0.0;  // ScaledInteger: value = raw * scale + offset
  double float_min = -std::numeric_limits<double>::max();  // Float minimum/maximum
  double float_max = std::numeric_limits<double>::max();
  int bits = 0;  // bits per value in the bytestream (Float: 32 or 64)
  int line = 0;  // XML line of the element

  // The range of the decoded values (for normalizing when the scan has no limits).
  std::pair<double, double> ValueRange() const;
};

struct ScanDesc {
  E57ScanInfo info;               // guid, name, pose, record_count, fields, flags
  uint64_t file_offset = 0;       // points' binary section [physical bytes]
  int line = 0;                   // XML line of the points element
  std::vector<FieldDesc> fields;  // prototype children = bytestreams, in order
  std::optional<std::pair<double, double>> intensity_limits;
  std::optional<std::pair<double, double>> color_limits[3];  // red, green, blue
  double acquisition_start = 0.0;  // acquisitionStart [GPS seconds]; 0 when absent
};

struct FileDesc {
  std::string guid, coordinate_metadata;
  std::optional<double> creation_gps_time;
  std::vector<ScanDesc> scans;
  size_t images2d = 0;
};

// Parses the XML section. Throws FormatError naming the file and the XML line for malformed
// XML, a missing or empty data3D, a bad number, or an unsupported prototype.
FileDesc ParseE57Xml(const std::string& path, const std::string& xml);

}  // namespace hm::formats::e57
