// Typed access to YAML nodes with messages that name the file and the key path
// (e.g. "session.yaml: rig.imu.acc_unit: expected one of m/s2, g").
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hm::formats {

// Loads a YAML file; throws FormatError with the parser's line for a syntax error.
YAML::Node LoadYamlFile(const std::string& path);

// All throw FormatError(file, line, "<key>: ...") when the node is missing or of the wrong type.
double YamlDouble(const YAML::Node& n, const std::string& file, const std::string& key);
long long YamlInt(const YAML::Node& n, const std::string& file, const std::string& key);
std::string YamlString(const YAML::Node& n, const std::string& file, const std::string& key);
std::vector<double> YamlDoubles(const YAML::Node& n, const std::string& file,
                                const std::string& key);
// {matrix: [16 numbers, row-major]} → rigid transform. Throws when not 16 finite numbers, the
// last row is not 0 0 0 1, or the rotation is not orthonormal within 1e-6.
Eigen::Isometry3d YamlRigid(const YAML::Node& n, const std::string& file, const std::string& key);
// The node form of a rigid transform: {matrix: [16]} in flow style.
YAML::Node RigidToYaml(const Eigen::Isometry3d& T);
// Source line (1-based) of a node, 0 when unknown.
int YamlLine(const YAML::Node& n);

// Euler angles as used at the config edge: R = Rz(rz)·Ry(ry)·Rx(rx) (FRAMES.md).
Eigen::Matrix3d RotationFromRxRyRz(double rx, double ry, double rz);

// A number node holding the shortest text that reads back to v (yaml-cpp's own conversion
// writes 17 digits: 0.06 would become 0.059999999999999998).
YAML::Node YamlNum(double v);

// Emits a node as block YAML text, ending with a newline.
std::string YamlToString(const YAML::Node& n);

}  // namespace hm::formats
