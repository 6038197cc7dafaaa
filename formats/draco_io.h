// Google Draco (.drc) point clouds through the Draco library: positions quantized to a bound on
// the position error, colour as an 8-bit COLOR attribute, every other field as a named GENERIC
// attribute, the georeference offset and caller key/values in the file's metadata. Draco
// headers stay in draco_io.cpp. Layout and metadata keys: docs/las-format.md ("Draco").
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>

#include "formats/point_cloud.h"

namespace hm::formats {

struct DracoWriteOptions {
  // Position quantization bits, 1..30. 0 = the fewest bits that keep every position within
  // max_position_error of its input (DracoPositionBits over the cloud's extent).
  int position_bits = 0;
  double max_position_error = 0.001;  // metres; used when position_bits == 0; > 0
  // Subtracted from positions before they are stored as float32 (Draco has no float64
  // positions, and float32 at UTM magnitudes has a 0.5 m step). Absent = the cloud's minimum
  // corner floored to a whole metre. Stored in the metadata as "georeference_offset".
  std::optional<Eigen::Vector3d> offset;
  int compression_level = 7;  // 0 (fastest) .. 10 (smallest), Draco's 10 - speed
  // Extra file-level metadata (e.g. "crs_wkt", "epsg", "session"); keys must not start with
  // "hybridmap_" nor be "georeference_offset".
  std::map<std::string, std::string> metadata;
};

struct DracoSummary {
  size_t points = 0;
  int position_bits = 0;
  double position_error_bound = 0.0;  // metres, guaranteed by the chosen bits (+ float32)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  size_t bytes = 0;
  double bits_per_point = 0.0;
};

// Smallest number of bits (1..30) such that Draco's uniform quantization of a cube of side
// `extent` metres keeps the error within `max_error`, or -1 when 30 bits do not suffice.
int DracoPositionBits(double extent, double max_error);
// The worst-case quantization error of `bits` over `extent` (half a quantization step).
double DracoQuantizationError(double extent, int bits);

// Encodes the cloud (xyz, red/green/blue as COLOR, each other field as GENERIC with its name
// in the attribute metadata) and writes it through AtomicFile. Throws FormatError naming the
// file for bad options, an empty cloud, or an encoder failure.
DracoSummary WriteDraco(const std::string& path, const PointCloud& cloud,
                        const DracoWriteOptions& options);

struct DracoData {
  PointCloud cloud;  // xyz = decoded position + offset (float64); fields by name
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::map<std::string, std::string> metadata;  // string entries, without the offset
};

// Decodes a .drc written by WriteDraco (or any Draco point cloud: unnamed GENERIC attributes
// become "generic_<id>"). Throws FormatError naming the file when it cannot be decoded.
DracoData ReadDraco(const std::string& path);

}  // namespace hm::formats
