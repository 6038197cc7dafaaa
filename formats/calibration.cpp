#include "formats/calibration.h"

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/yaml_util.h"

namespace hm::formats {

RingIntrinsics IntrinsicsFromYaml(const YAML::Node& n, const std::string& file,
                                  const std::string& key) {
  if (!n.IsDefined() || !n.IsMap()) throw FormatError(file, YamlLine(n), key + ": missing map");
  RingIntrinsics k;
  k.u0 = YamlDouble(n["u0"], file, key + ".u0");
  k.v0 = YamlDouble(n["v0"], file, key + ".v0");
  k.c = YamlDouble(n["c"], file, key + ".c");
  k.d = YamlDouble(n["d"], file, key + ".d");
  k.e = YamlDouble(n["e"], file, key + ".e");
  k.a = YamlDoubles(n["a"], file, key + ".a");
  if (k.a.size() < 2) throw FormatError(file, YamlLine(n), key + ".a: need at least a0 and a1");
  if (std::abs(k.c - k.d * k.e) < 1e-9) {
    throw FormatError(file, YamlLine(n), key + ": affine matrix [[c,d],[e,1]] is singular");
  }
  return k;
}

ImageGeometry ImageGeometryFromYaml(const YAML::Node& n, const std::string& file,
                                    const std::string& key) {
  if (!n.IsDefined() || !n.IsMap()) throw FormatError(file, YamlLine(n), key + ": missing map");
  ImageGeometry g;
  g.rows = int(YamlInt(n["rows"], file, key + ".rows"));
  g.cols = int(YamlInt(n["cols"], file, key + ".cols"));
  g.ring_min_px = YamlDouble(n["ring_min_px"], file, key + ".ring_min_px");
  g.ring_max_px = YamlDouble(n["ring_max_px"], file, key + ".ring_max_px");
  if (g.rows <= 0 || g.cols <= 0)
    throw FormatError(file, YamlLine(n), key + ": rows/cols must be > 0");
  if (g.ring_min_px < 0 || g.ring_max_px <= g.ring_min_px) {
    throw FormatError(file, YamlLine(n), key + ": need 0 <= ring_min_px < ring_max_px");
  }
  return g;
}

Calibration CalibrationFromYaml(const YAML::Node& n, const std::string& file) {
  if (!n.IsDefined() || !n.IsMap()) {
    throw FormatError(file, YamlLine(n),
                      "top level must be a map (camera_from_lidar, intrinsics, "
                      "image)");
  }
  Calibration cal;
  try {  // a scalar where a map is expected throws from yaml-cpp itself (found by fuzzing)
    cal.camera_from_lidar = YamlRigid(n["camera_from_lidar"], file, "camera_from_lidar");
    cal.intrinsics = IntrinsicsFromYaml(n["intrinsics"], file, "intrinsics");
    cal.image = ImageGeometryFromYaml(n["image"], file, "image");
  } catch (const YAML::Exception& e) {
    throw FormatError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed YAML: " + e.msg);
  }
  return cal;
}

Calibration ReadCalibration(const std::string& path) {
  return CalibrationFromYaml(LoadYamlFile(path), path);
}

YAML::Node CalibrationToYaml(const Calibration& cal) {
  YAML::Node n;
  n["camera_from_lidar"] = RigidToYaml(cal.camera_from_lidar);
  YAML::Node k;
  k["u0"] = YamlNum(cal.intrinsics.u0);
  k["v0"] = YamlNum(cal.intrinsics.v0);
  k["c"] = YamlNum(cal.intrinsics.c);
  k["d"] = YamlNum(cal.intrinsics.d);
  k["e"] = YamlNum(cal.intrinsics.e);
  YAML::Node a(YAML::NodeType::Sequence);
  for (double x : cal.intrinsics.a) a.push_back(YamlNum(x));
  a.SetStyle(YAML::EmitterStyle::Flow);
  k["a"] = a;
  n["intrinsics"] = k;
  YAML::Node g;
  g["rows"] = cal.image.rows;
  g["cols"] = cal.image.cols;
  g["ring_min_px"] = YamlNum(cal.image.ring_min_px);
  g["ring_max_px"] = YamlNum(cal.image.ring_max_px);
  n["image"] = g;
  return n;
}

void WriteCalibration(const std::string& path, const Calibration& cal, const YAML::Node& extra) {
  YAML::Node n = CalibrationToYaml(cal);
  if (extra.IsDefined() && extra.IsMap()) {
    for (auto it = extra.begin(); it != extra.end(); ++it) n[it->first.Scalar()] = it->second;
  }
  WriteFileAtomic(path, YamlToString(n));
}

}  // namespace hm::formats
