#include "stages/register/tls_input.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/e57.h"
#include "formats/error.h"
#include "formats/las.h"
#include "formats/laz.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/ptx.h"
#include "formats/yaml_util.h"
#include "stages/common/stage.h"

namespace hm::reg {
namespace fs = std::filesystem;

std::string MapToRegister(const std::string& map_path, const std::string& work_dir) {
  const auto work = [&](const std::string& rel) { return work_dir + "/" + rel; };
  if (!map_path.empty()) {
    const fs::path p(map_path);
    return p.is_absolute() ? p.string() : work(map_path);
  }
  for (const char* rel : {"fine/map.ply", "coarse/map.ply"}) {
    if (fs::exists(work(rel))) return work(rel);
  }
  throw DataError("register: no map to register: neither " + work("fine/map.ply") + " nor " +
                  work("coarse/map.ply") + " exists (run fine or coarse)");
}

std::string CloudFormat(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty()) ext = ext.substr(1);
  for (auto& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

std::vector<Eigen::Vector3d> ReadCloudPositions(const std::string& path,
                                                const std::string& format) {
  if (format == "ptx") return formats::ReadPtx(path).cloud.xyz;
  if (format == "ply") return formats::ReadPly(path).cloud.xyz;
  if (format == "pcd") return formats::ReadPcd(path).xyz;
  if (format == "las") return formats::ReadLas(path).cloud.xyz;
  if (format == "laz") return formats::ReadLaz(path).cloud.xyz;
  if (format == "e57") return formats::ReadE57(path).cloud.xyz;  // every scan, poses applied
  throw DataError(path + ": unknown point-cloud format '" + format + "'");
}

TlsReference ReadTlsReference(const formats::IndexedTls& tls) {
  if (!tls.present) throw DataError("register: the session has no tls/tls.yaml");
  TlsReference ref;
  const YAML::Node y = formats::LoadYamlFile(tls.yaml_path);
  const std::string& f = tls.yaml_path;
  if (y["initial_guess"] && y["initial_guess"]["tls_from_map"]) {
    ref.guess_tls_from_map =
        formats::YamlRigid(y["initial_guess"]["tls_from_map"], f, "initial_guess.tls_from_map");
  }
  if (y["control_points"]) {
    const YAML::Node cps = y["control_points"];
    for (size_t i = 0; i < cps.size(); ++i) {
      const std::string key = "control_points[" + std::to_string(i) + "]";
      const auto m = formats::YamlDoubles(cps[i]["map"], f, key + ".map");
      const auto t = formats::YamlDoubles(cps[i]["tls"], f, key + ".tls");
      if (m.size() != 3 || t.size() != 3) {
        throw formats::FormatError(f, formats::YamlLine(cps[i]),
                                   key + ": map and tls must be [x, y, z]");
      }
      ref.cp_map.emplace_back(m[0], m[1], m[2]);
      ref.cp_tls.emplace_back(t[0], t[1], t[2]);
    }
  }
  for (size_t i = 0; i < tls.scan_paths.size(); ++i) {
    const std::string fmt = i < tls.scan_formats.size() ? tls.scan_formats[i] : "";
    std::vector<Eigen::Vector3d> p;
    if (fmt == "e57") {
      formats::E57Data e = formats::ReadE57(tls.scan_paths[i]);  // every scan, poses applied
      ref.notes.insert(ref.notes.end(), e.notes.begin(), e.notes.end());
      p = std::move(e.cloud.xyz);
    } else {
      p = ReadCloudPositions(tls.scan_paths[i], fmt);
    }
    ref.scan_points.push_back(p.size());
    ref.points.insert(ref.points.end(), p.begin(), p.end());
  }
  if (ref.points.empty()) throw DataError(f + ": the reference scans hold no points");
  return ref;
}

Eigen::Isometry3d ReadMatrixText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> m(i / 4, i % 4))) throw DataError(path + ": expected 16 numbers (4x4)");
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9 ||
      (m.block<3, 3>(0, 0).transpose() * m.block<3, 3>(0, 0) - Eigen::Matrix3d::Identity()).norm() >
          1e-6) {
    throw DataError(path + ": not a rigid transform");
  }
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

std::string MatrixText(const Eigen::Isometry3d& T) {
  std::ostringstream s;
  s.precision(12);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s << (c ? " " : "") << T.matrix()(r, c);
    s << "\n";
  }
  return s.str();
}

}  // namespace hm::reg
