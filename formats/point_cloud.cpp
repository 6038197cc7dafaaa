#include "formats/point_cloud.h"

#include <stdexcept>

namespace hm::formats {

int ScalarSize(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kUInt8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUInt32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kFloat64:
      return 8;
  }
  return 0;
}

bool ScalarFromPlyName(const std::string& n, ScalarType* out) {
  struct Entry {
    const char* a;
    const char* b;
    ScalarType t;
  };
  static const Entry kTable[] = {
      {"char", "int8", ScalarType::kInt8},        {"uchar", "uint8", ScalarType::kUInt8},
      {"short", "int16", ScalarType::kInt16},     {"ushort", "uint16", ScalarType::kUInt16},
      {"int", "int32", ScalarType::kInt32},       {"uint", "uint32", ScalarType::kUInt32},
      {"float", "float32", ScalarType::kFloat32}, {"double", "float64", ScalarType::kFloat64}};
  for (const Entry& e : kTable) {
    if (n == e.a || n == e.b) {
      *out = e.t;
      return true;
    }
  }
  return false;
}

const char* PlyName(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
      return "char";
    case ScalarType::kUInt8:
      return "uchar";
    case ScalarType::kInt16:
      return "short";
    case ScalarType::kUInt16:
      return "ushort";
    case ScalarType::kInt32:
      return "int";
    case ScalarType::kUInt32:
      return "uint";
    case ScalarType::kFloat32:
      return "float";
    case ScalarType::kFloat64:
      return "double";
  }
  return "float";
}

bool ScalarFromPcd(char type, int size, ScalarType* out) {
  if (type == 'F' && size == 4)
    *out = ScalarType::kFloat32;
  else if (type == 'F' && size == 8)
    *out = ScalarType::kFloat64;
  else if (type == 'I' && size == 1)
    *out = ScalarType::kInt8;
  else if (type == 'I' && size == 2)
    *out = ScalarType::kInt16;
  else if (type == 'I' && size == 4)
    *out = ScalarType::kInt32;
  else if (type == 'U' && size == 1)
    *out = ScalarType::kUInt8;
  else if (type == 'U' && size == 2)
    *out = ScalarType::kUInt16;
  else if (type == 'U' && size == 4)
    *out = ScalarType::kUInt32;
  else
    return false;
  return true;
}

char PcdTypeLetter(ScalarType t) {
  switch (t) {
    case ScalarType::kFloat32:
    case ScalarType::kFloat64:
      return 'F';
    case ScalarType::kInt8:
    case ScalarType::kInt16:
    case ScalarType::kInt32:
      return 'I';
    default:
      return 'U';
  }
}

const ScalarField* PointCloud::Find(const std::string& name) const {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

ScalarField* PointCloud::Find(const std::string& name) {
  for (auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

ScalarField& PointCloud::AddField(const std::string& name, ScalarType type, double fill) {
  ScalarField* f = Find(name);
  if (!f) {
    fields.push_back(ScalarField{name, type, {}});
    f = &fields.back();
  }
  f->type = type;
  f->values.assign(xyz.size(), fill);
  return *f;
}

void PointCloud::CheckConsistent() const {
  for (const auto& f : fields) {
    if (f.values.size() != xyz.size()) {
      throw std::logic_error("field '" + f.name + "' has " + std::to_string(f.values.size()) +
                             " values for " + std::to_string(xyz.size()) + " points");
    }
  }
}

}  // namespace hm::formats
