#include "formats/session.h"

#include <cmath>
#include <functional>
#include <regex>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"
#include "formats/yaml_util.h"

namespace hm::formats {

std::string Problem::ToString() const { return FormatError::Compose(file, line, message); }

Eigen::Isometry3d SessionMeta::CameraFromLidarInitial() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = RotationFromRxRyRz(camera_from_lidar_rxyz[0], camera_from_lidar_rxyz[1],
                                  camera_from_lidar_rxyz[2]);
  T.translation() = Eigen::Vector3d(camera_from_lidar_txyz[0], camera_from_lidar_txyz[1],
                                    camera_from_lidar_txyz[2]);
  return T;
}

namespace {

// Runs one field parse; a FormatError becomes a problem instead of ending the parse.
void Try(Diagnostics* diag, const std::string& file, const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    diag->Add(e.file(), e.line(), e.message());
  } catch (const YAML::Exception& e) {
    diag->Add(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed section: " + e.msg);
  }
}

// n[key] when n is a map, else an empty node (reported as missing by the Yaml* readers).
YAML::Node Sub(const YAML::Node& n, const std::string& key) {
  return n.IsDefined() && n.IsMap() ? n[key] : YAML::Node();
}

bool IsoUtc(const std::string& s) {
  static const std::regex kIso(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|[+-]00:?00))");
  return std::regex_match(s, kIso);
}

}  // namespace

SessionMeta SessionMetaFromYaml(const YAML::Node& n, const std::string& file, Diagnostics* diag) {
  SessionMeta m;
  if (!n.IsMap()) {
    diag->Add(file, 0, "top level must be a map");
    return m;
  }
  static const std::vector<std::string> kTop = {
      "format_version", "session_id", "site",       "recorded_at", "rig",
      "georeference",   "roi",        "calibration"};
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(kTop.begin(), kTop.end(), k) == kTop.end()) {
      diag->Add(file, YamlLine(it->first), "unknown key '" + k + "'");
    }
  }
  bool version_ok = false;
  Try(diag, file, [&] {
    long long v = YamlInt(n["format_version"], file, "format_version");
    if (v != 1) {
      throw FormatError(
          file, YamlLine(n["format_version"]),
          "format_version: unknown version " + std::to_string(v) + " (this build reads version 1)");
    }
    m.format_version = int(v);
    version_ok = true;
  });
  if (!version_ok) return m;  // other keys mean nothing under an unknown version
  Try(diag, file, [&] { m.session_id = YamlString(n["session_id"], file, "session_id"); });
  Try(diag, file, [&] {
    if (!std::regex_match(m.session_id, std::regex("[A-Za-z0-9._-]+"))) {
      throw FormatError(file, YamlLine(n["session_id"]),
                        "session_id: only letters, digits, '.', '_' and '-' are allowed");
    }
  });
  Try(diag, file, [&] { m.site = YamlString(n["site"], file, "site"); });
  Try(diag, file, [&] {
    m.recorded_at = YamlString(n["recorded_at"], file, "recorded_at");
    if (!IsoUtc(m.recorded_at)) {
      throw FormatError(file, YamlLine(n["recorded_at"]),
                        "recorded_at: expected ISO 8601 UTC, e.g. 2026-12-12T08:00:00Z");
    }
  });
  const YAML::Node rig = Sub(n, "rig");  // n["rig"] of a const map without it is a zombie node
  if (!rig.IsDefined() || !rig.IsMap()) {
    diag->Add(file, YamlLine(n), "rig: missing map");
    return m;
  }
  const YAML::Node lidar = Sub(rig, "lidar");
  Try(diag, file, [&] {
    m.lidar.model = YamlString(Sub(lidar, "model"), file, "rig.lidar.model");
    m.lidar.fov_horizontal_deg =
        YamlDouble(Sub(Sub(lidar, "fov_deg"), "horizontal"), file, "rig.lidar.fov_deg.horizontal");
    m.lidar.fov_vertical_min_deg = YamlDouble(Sub(Sub(lidar, "fov_deg"), "vertical_min"), file,
                                              "rig.lidar.fov_deg.vertical_min");
    m.lidar.fov_vertical_max_deg = YamlDouble(Sub(Sub(lidar, "fov_deg"), "vertical_max"), file,
                                              "rig.lidar.fov_deg.vertical_max");
    m.lidar.range_min_m =
        YamlDouble(Sub(Sub(lidar, "range_m"), "min"), file, "rig.lidar.range_m.min");
    m.lidar.range_max_m =
        YamlDouble(Sub(Sub(lidar, "range_m"), "max"), file, "rig.lidar.range_m.max");
    if (m.lidar.fov_vertical_min_deg >= m.lidar.fov_vertical_max_deg) {
      throw FormatError(file, YamlLine(lidar), "rig.lidar.fov_deg: vertical_min >= vertical_max");
    }
    if (m.lidar.range_min_m <= 0 || m.lidar.range_max_m <= m.lidar.range_min_m) {
      throw FormatError(file, YamlLine(lidar), "rig.lidar.range_m: need 0 < min < max");
    }
  });
  const YAML::Node cam = Sub(rig, "camera");
  Try(diag, file,
      [&] { m.camera.model = YamlString(Sub(cam, "model"), file, "rig.camera.model"); });
  Try(diag, file,
      [&] { m.camera.image = ImageGeometryFromYaml(Sub(cam, "image"), file, "rig.camera.image"); });
  Try(diag, file, [&] {
    m.camera.intrinsics = IntrinsicsFromYaml(Sub(cam, "intrinsics"), file, "rig.camera.intrinsics");
  });
  Try(diag, file, [&] {
    const YAML::Node c = Sub(rig, "camera_from_lidar");
    const char* keys[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
    for (int i = 0; i < 6; ++i) {
      double v = YamlDouble(Sub(c, keys[i]), file, std::string("rig.camera_from_lidar.") + keys[i]);
      if (i < 3)
        m.camera_from_lidar_rxyz[i] = v;
      else
        m.camera_from_lidar_txyz[i - 3] = v;
    }
  });
  const YAML::Node g = Sub(rig, "gimbal");
  Try(diag, file, [&] {
    m.gimbal.base_from_yaw = YamlRigid(Sub(g, "base_from_yaw"), file, "rig.gimbal.base_from_yaw");
  });
  Try(diag, file, [&] {
    m.gimbal.yaw_from_pitch =
        YamlRigid(Sub(g, "yaw_from_pitch"), file, "rig.gimbal.yaw_from_pitch");
  });
  Try(diag, file, [&] {
    m.gimbal.pitch_from_lidar =
        YamlRigid(Sub(g, "pitch_from_lidar"), file, "rig.gimbal.pitch_from_lidar");
  });
  Try(diag, file, [&] {
    m.gimbal.encoder_sigma_deg =
        YamlDouble(Sub(g, "encoder_sigma_deg"), file, "rig.gimbal.encoder_sigma_deg");
    if (m.gimbal.encoder_sigma_deg < 0) {
      throw FormatError(file, YamlLine(Sub(g, "encoder_sigma_deg")),
                        "rig.gimbal.encoder_sigma_deg: must be >= 0");
    }
  });
  const YAML::Node imu = Sub(rig, "imu");
  Try(diag, file, [&] {
    m.imu.acc_unit = YamlString(Sub(imu, "acc_unit"), file, "rig.imu.acc_unit");
    if (m.imu.acc_unit != "g" && m.imu.acc_unit != "m/s2") {
      throw FormatError(file, YamlLine(Sub(imu, "acc_unit")),
                        "rig.imu.acc_unit: expected 'g' or 'm/s2', found '" + m.imu.acc_unit + "'");
    }
  });
  Try(diag, file, [&] {
    m.imu.lidar_from_imu = YamlRigid(Sub(imu, "lidar_from_imu"), file, "rig.imu.lidar_from_imu");
  });
  if (const YAML::Node geo = n["georeference"]; geo.IsDefined() && !geo.IsNull()) {
    Try(diag, file, [&] {
      m.georeference.lat_deg =
          YamlDouble(Sub(Sub(geo, "origin"), "lat"), file, "georeference.origin.lat");
      m.georeference.lon_deg =
          YamlDouble(Sub(Sub(geo, "origin"), "lon"), file, "georeference.origin.lon");
      m.georeference.h_m = YamlDouble(Sub(Sub(geo, "origin"), "h"), file, "georeference.origin.h");
      m.georeference.heading_deg =
          YamlDouble(Sub(geo, "heading_deg"), file, "georeference.heading_deg");
      m.georeference.crs = YamlString(Sub(geo, "crs"), file, "georeference.crs");
      if (std::abs(m.georeference.lat_deg) > 90 || std::abs(m.georeference.lon_deg) > 180) {
        throw FormatError(file, YamlLine(geo), "georeference.origin: lat/lon out of range");
      }
      if (!std::regex_match(m.georeference.crs, std::regex("EPSG:[0-9]+"))) {
        throw FormatError(file, YamlLine(Sub(geo, "crs")),
                          "georeference.crs: expected 'EPSG:<code>'");
      }
      m.georeference.present = true;
    });
  }
  if (const YAML::Node roi = n["roi"]; roi.IsDefined() && !roi.IsNull()) {
    Try(diag, file, [&] {
      const YAML::Node poly = Sub(roi, "polygon");
      if (!poly.IsSequence() || poly.size() < 3) {
        throw FormatError(file, YamlLine(roi), "roi.polygon: need at least 3 [x, y] vertices");
      }
      for (size_t i = 0; i < poly.size(); ++i) {
        std::vector<double> xy =
            YamlDoubles(poly[i], file, "roi.polygon[" + std::to_string(i) + "]");
        if (xy.size() != 2) {
          throw FormatError(file, YamlLine(poly[i]),
                            "roi.polygon[" + std::to_string(i) + "]: expected [x, y]");
        }
        m.roi.polygon.emplace_back(xy[0], xy[1]);
      }
      m.roi.z_min = YamlDouble(Sub(roi, "z_min"), file, "roi.z_min");
      m.roi.z_max = YamlDouble(Sub(roi, "z_max"), file, "roi.z_max");
      if (m.roi.z_max <= m.roi.z_min) throw FormatError(file, YamlLine(roi), "roi: z_max <= z_min");
      m.roi.present = true;
    });
  }
  if (const YAML::Node c = n["calibration"]; c.IsDefined() && !c.IsNull()) {
    Try(diag, file, [&] {
      m.calibration.station = YamlString(Sub(c, "station"), file, "calibration.station");
      m.calibration.state = int(YamlInt(Sub(c, "state"), file, "calibration.state"));
      m.calibration.present = true;
    });
  }
  return m;
}

YAML::Node SessionMetaToYaml(const SessionMeta& m) {
  YAML::Node n;
  n["format_version"] = m.format_version;
  n["session_id"] = m.session_id;
  n["site"] = m.site;
  n["recorded_at"] = m.recorded_at;
  YAML::Node rig;
  rig["lidar"]["model"] = m.lidar.model;
  rig["lidar"]["fov_deg"]["horizontal"] = YamlNum(m.lidar.fov_horizontal_deg);
  rig["lidar"]["fov_deg"]["vertical_min"] = YamlNum(m.lidar.fov_vertical_min_deg);
  rig["lidar"]["fov_deg"]["vertical_max"] = YamlNum(m.lidar.fov_vertical_max_deg);
  rig["lidar"]["range_m"]["min"] = YamlNum(m.lidar.range_min_m);
  rig["lidar"]["range_m"]["max"] = YamlNum(m.lidar.range_max_m);
  Calibration tmp;
  tmp.intrinsics = m.camera.intrinsics;
  tmp.image = m.camera.image;
  YAML::Node cal = CalibrationToYaml(tmp);
  rig["camera"]["model"] = m.camera.model;
  rig["camera"]["image"] = cal["image"];
  rig["camera"]["intrinsics"] = cal["intrinsics"];
  const char* keys[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  for (int i = 0; i < 6; ++i) {
    rig["camera_from_lidar"][keys[i]] =
        YamlNum(i < 3 ? m.camera_from_lidar_rxyz[i] : m.camera_from_lidar_txyz[i - 3]);
  }
  rig["gimbal"]["base_from_yaw"] = RigidToYaml(m.gimbal.base_from_yaw);
  rig["gimbal"]["yaw_from_pitch"] = RigidToYaml(m.gimbal.yaw_from_pitch);
  rig["gimbal"]["pitch_from_lidar"] = RigidToYaml(m.gimbal.pitch_from_lidar);
  rig["gimbal"]["encoder_sigma_deg"] = YamlNum(m.gimbal.encoder_sigma_deg);
  rig["imu"]["acc_unit"] = m.imu.acc_unit;
  rig["imu"]["lidar_from_imu"] = RigidToYaml(m.imu.lidar_from_imu);
  n["rig"] = rig;
  if (m.georeference.present) {
    n["georeference"]["origin"]["lat"] = YamlNum(m.georeference.lat_deg);
    n["georeference"]["origin"]["lon"] = YamlNum(m.georeference.lon_deg);
    n["georeference"]["origin"]["h"] = YamlNum(m.georeference.h_m);
    n["georeference"]["heading_deg"] = YamlNum(m.georeference.heading_deg);
    n["georeference"]["crs"] = m.georeference.crs;
  }
  if (m.roi.present) {
    YAML::Node poly(YAML::NodeType::Sequence);
    for (const auto& p : m.roi.polygon) {
      YAML::Node xy(YAML::NodeType::Sequence);
      xy.push_back(YamlNum(p.x()));
      xy.push_back(YamlNum(p.y()));
      xy.SetStyle(YAML::EmitterStyle::Flow);
      poly.push_back(xy);
    }
    n["roi"]["polygon"] = poly;
    n["roi"]["z_min"] = YamlNum(m.roi.z_min);
    n["roi"]["z_max"] = YamlNum(m.roi.z_max);
  }
  if (m.calibration.present) {
    n["calibration"]["station"] = m.calibration.station;
    n["calibration"]["state"] = m.calibration.state;
  }
  return n;
}

void WriteSessionYaml(const std::string& path, const SessionMeta& m) {
  WriteFileAtomic(path, YamlToString(SessionMetaToYaml(m)));
}

void WriteFramesCsv(const std::string& path, const std::vector<FrameRow>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows)
    cells.push_back({std::to_string(r.id), FormatFixed(r.stamp, 9), r.file});
  WriteCsv(path, {"id", "stamp", "file"}, cells);
}

void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows) {
    cells.push_back({FormatFixed(r.stamp, 9), FormatDouble(r.gyro.x()), FormatDouble(r.gyro.y()),
                     FormatDouble(r.gyro.z()), FormatDouble(r.acc.x()), FormatDouble(r.acc.y()),
                     FormatDouble(r.acc.z())});
  }
  WriteCsv(path, {"stamp", "gx", "gy", "gz", "ax", "ay", "az"}, cells);
}

std::vector<ImuSample> ReadImuCsv(const std::string& path) {
  const CsvTable t = ReadCsv(path);
  const std::vector<std::string> names = {"stamp", "gx", "gy", "gz", "ax", "ay", "az"};
  std::vector<size_t> col;
  for (const std::string& n : names) {
    const int i = t.Column(n);
    if (i < 0) throw FormatError(path, 1, "no column " + n);
    col.push_back(static_cast<size_t>(i));
  }
  std::vector<ImuSample> out(t.rows.size());
  std::vector<double> v(names.size());
  for (size_t r = 0; r < t.rows.size(); ++r) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (!ParseDouble(t.rows[r][col[c]], &v[c]) || !std::isfinite(v[c])) {
        throw FormatError(path, t.lines[r], "bad number in " + names[c]);
      }
    }
    out[r].stamp = v[0];
    out[r].gyro = Eigen::Vector3d(v[1], v[2], v[3]);
    out[r].acc = Eigen::Vector3d(v[4], v[5], v[6]);
  }
  return out;
}

void WriteImagesCsv(const std::string& path, const std::vector<ImageRow>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows)
    cells.push_back({FormatFixed(r.stamp, 9), r.file, FormatDouble(r.exposure_us)});
  WriteCsv(path, {"stamp", "file", "exposure_us"}, cells);
}

void WriteScansCsv(const std::string& path, const std::vector<ScanRow>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows) {
    cells.push_back({std::to_string(r.state), FormatDouble(r.pitch_deg), FormatDouble(r.yaw_deg),
                     FormatFixed(r.stamp_start, 9), FormatFixed(r.stamp_end, 9), r.file});
  }
  WriteCsv(path, {"state", "pitch_deg", "yaw_deg", "stamp_start", "stamp_end", "file"}, cells);
}

void WriteStationImagesCsv(const std::string& path, const std::vector<StationImageRow>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows)
    cells.push_back({std::to_string(r.state), r.file, FormatDouble(r.exposure_us)});
  WriteCsv(path, {"state", "file", "exposure_us"}, cells);
}

void WriteStationYaml(const std::string& path, const Station& s) {
  YAML::Node n;
  n["id"] = s.id;
  n["map_from_base"] = RigidToYaml(s.map_from_base);
  WriteFileAtomic(path, YamlToString(n));
}

void WriteTlsYaml(const std::string& path, const TlsInfo& t) {
  YAML::Node n;
  YAML::Node scans(YAML::NodeType::Sequence);
  for (const auto& s : t.scans) {
    YAML::Node e;
    e["file"] = s.file;
    e["format"] = s.format;
    scans.push_back(e);
  }
  n["scans"] = scans;
  if (t.has_initial_guess) n["initial_guess"]["tls_from_map"] = RigidToYaml(t.tls_from_map_initial);
  if (!t.control_points.empty()) {
    YAML::Node cps(YAML::NodeType::Sequence);
    for (const auto& [map, tls] : t.control_points) {
      YAML::Node cp;
      for (int i = 0; i < 3; ++i) cp["map"].push_back(YamlNum(map[i]));
      for (int i = 0; i < 3; ++i) cp["tls"].push_back(YamlNum(tls[i]));
      cp["map"].SetStyle(YAML::EmitterStyle::Flow);
      cp["tls"].SetStyle(YAML::EmitterStyle::Flow);
      cps.push_back(cp);
    }
    n["control_points"] = cps;
  }
  WriteFileAtomic(path, YamlToString(n));
}

}  // namespace hm::formats
