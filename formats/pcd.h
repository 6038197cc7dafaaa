// PCL's PCD format, v0.7: DATA ascii, binary and binary_compressed (LZF), scalar fields
// with COUNT 1. Session LiDAR files carry the fields x y z intensity t (float32).
#pragma once

#include <string>

#include "formats/point_cloud.h"

namespace hm::formats {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

// Reads every field; x, y, z become positions, all other fields (COUNT 1) become scalar
// fields. Throws FormatError naming the file (and header line) for a bad header, a truncated
// body or an unsupported layout.
PointCloud ReadPcd(const std::string& path);
PointCloud ParsePcd(const std::string& bytes, const std::string& path);

// Writes atomically; positions as float32 (or float64 when cloud.position_type says so).
void WritePcd(const std::string& path, const PointCloud& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);
std::string EncodePcd(const PointCloud& cloud, PcdEncoding encoding);

// LZF as used by PCL's binary_compressed (liblzf format). Exposed for tests.
std::string LzfCompress(const std::string& in);
// Throws std::runtime_error on a corrupt stream or a size mismatch.
std::string LzfDecompress(const std::string& in, size_t expected_size);

}  // namespace hm::formats
