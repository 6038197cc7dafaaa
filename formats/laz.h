// LAZ: LAS 1.4 with LASzip-compressed point data (compressor 3, "layered chunked", the one
// LASzip 3 and laz-perf use for point formats 6-10), written from the published format
// description. We write and read point formats 6 and 7 (items POINT14 v3 and RGB14 v3); the
// layout and the rules we follow are in docs/las-format.md. Other LAZ flavours (compressor 2
// for formats 0-5, NIR14, extra bytes, variable chunks) are refused with a FormatError.
//
// The functions have the shape of the LAS ones in formats/las.h: LasWriter writes LAZ when
// LasWriteOptions::laz_chunk_points > 0, and ReadLas / ReadLasHeader read LAZ as well as LAS.
#pragma once

#include <cstdint>
#include <string>

#include "formats/las.h"

namespace hm::formats {

// Writes `cloud` as LAZ (PDRF 7) in chunks of `chunk_points` (> 0) points, compressed in
// parallel. Throws FormatError as WriteLas does.
LasSummary WriteLaz(const std::string& path, const PointCloud& cloud, LasWriteOptions options,
                    uint32_t chunk_points);

// Reads a LAZ file into the same LasData as ReadLas. Throws FormatError naming the file and
// the reason: not compressed, an unsupported compressor version or item set, a wrong chunk
// table, a truncated or corrupt chunk.
LasData ReadLaz(const std::string& path);

}  // namespace hm::formats
