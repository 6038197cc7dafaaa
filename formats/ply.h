// Stanford PLY: ascii, binary_little_endian and binary_big_endian. Vertices with x, y, z and
// any number of extra scalar properties; an optional face element (vertex_indices list) with
// per-face scalars. Other elements are skipped.
#pragma once

#include <string>

#include "formats/point_cloud.h"

namespace hm::formats {

enum class PlyEncoding { kAscii, kBinaryLittleEndian };

struct PlyData {
  PointCloud cloud;   // vertices and their properties
  TriangleMesh mesh;  // faces (vertices shared with cloud.xyz); empty when no face element
};

// Throws FormatError naming the file (and header line) for a bad header or truncated body.
PlyData ReadPly(const std::string& path);
PlyData ParsePly(const std::string& bytes, const std::string& path);

void WritePly(const std::string& path, const PointCloud& cloud,
              PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);
// A mesh with per-face fields (e.g. material_id); vertices carry no extra fields.
void WritePlyMesh(const std::string& path, const TriangleMesh& mesh,
                  PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

}  // namespace hm::formats
