#include "formats/yaml_util.h"

#include <cmath>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"

namespace hm::formats {

int YamlLine(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  return n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::string text = ReadFile(path);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
}

namespace {
[[noreturn]] void Fail(const YAML::Node& n, const std::string& file, const std::string& key,
                       const std::string& what) {
  throw FormatError(file, YamlLine(n), key + ": " + what);
}
void Require(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsDefined() || n.IsNull()) throw FormatError(file, 0, key + ": missing");
}
}  // namespace

double YamlDouble(const YAML::Node& n, const std::string& file, const std::string& key) {
  Require(n, file, key);
  if (!n.IsScalar()) Fail(n, file, key, "expected a number");
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(n, file, key, "expected a number, found '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(n, file, key, "must be finite, found '" + n.Scalar() + "'");
  return v;
}

long long YamlInt(const YAML::Node& n, const std::string& file, const std::string& key) {
  Require(n, file, key);
  if (!n.IsScalar()) Fail(n, file, key, "expected an integer");
  try {
    return n.as<long long>();
  } catch (const YAML::Exception&) {
    Fail(n, file, key, "expected an integer, found '" + n.Scalar() + "'");
  }
}

std::string YamlString(const YAML::Node& n, const std::string& file, const std::string& key) {
  Require(n, file, key);
  if (!n.IsScalar()) Fail(n, file, key, "expected a string");
  return n.Scalar();
}

std::vector<double> YamlDoubles(const YAML::Node& n, const std::string& file,
                                const std::string& key) {
  Require(n, file, key);
  if (!n.IsSequence()) Fail(n, file, key, "expected a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    out.push_back(YamlDouble(n[i], file, key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Eigen::Isometry3d YamlRigid(const YAML::Node& n, const std::string& file, const std::string& key) {
  Require(n, file, key);
  if (!n.IsMap()) Fail(n, file, key, "expected {matrix: [16 numbers]}");
  std::vector<double> m = YamlDoubles(n["matrix"], file, key + ".matrix");
  if (m.size() != 16) {
    Fail(n, file, key + ".matrix", "expected 16 numbers, found " + std::to_string(m.size()));
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = m[4 * r + c];
  }
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    Fail(n, file, key + ".matrix", "last row must be 0 0 0 1");
  }
  Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    Fail(n, file, key + ".matrix", "rotation part is not a proper orthonormal matrix");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

YAML::Node RigidToYaml(const Eigen::Isometry3d& T) {
  YAML::Node n;
  YAML::Node m(YAML::NodeType::Sequence);
  Eigen::Matrix4d M = T.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(YamlNum(M(r, c)));
  }
  m.SetStyle(YAML::EmitterStyle::Flow);
  n["matrix"] = m;
  return n;
}

YAML::Node YamlNum(double v) { return YAML::Node(FormatDouble(v)); }

Eigen::Matrix3d RotationFromRxRyRz(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::string YamlToString(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << n;
  return std::string(e.c_str()) + "\n";
}

}  // namespace hm::formats
