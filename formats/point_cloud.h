// The in-memory cloud that the PCD and PLY readers and writers exchange: positions plus any
// number of named scalar fields (intensity, t, scan_id, red, ...), each with the storage type
// it has (or will have) on disk. Values are held as double so that one type serves every file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace hm::formats {

enum class ScalarType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

int ScalarSize(ScalarType t);
// PLY names ("char", "uchar", ..., "float", "double"; also "int8", "float32", ...).
bool ScalarFromPlyName(const std::string& name, ScalarType* out);
const char* PlyName(ScalarType t);
// PCD TYPE letter + SIZE.
bool ScalarFromPcd(char type, int size, ScalarType* out);
char PcdTypeLetter(ScalarType t);

struct ScalarField {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  std::vector<double> values;  // one per point
};

struct PointCloud {
  // Positions in the file's frame. Stored as double; written as float32 unless
  // position_type says otherwise.
  std::vector<Eigen::Vector3d> xyz;
  ScalarType position_type = ScalarType::kFloat32;
  std::vector<ScalarField> fields;

  size_t size() const { return xyz.size(); }
  // nullptr when absent.
  const ScalarField* Find(const std::string& name) const;
  ScalarField* Find(const std::string& name);
  // Adds (or replaces) a field, sized to the cloud, filled with `fill`.
  ScalarField& AddField(const std::string& name, ScalarType type, double fill = 0.0);
  // Throws std::logic_error when a field's size differs from xyz.size().
  void CheckConsistent() const;
};

// A triangle mesh with per-face scalar fields (e.g. material_id), for scene meshes.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::vector<ScalarField> face_fields;
};

}  // namespace hm::formats
