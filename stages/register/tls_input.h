// Reading the TLS reference of a session: tls/tls.yaml (docs/session-format.md) and its scans
// in the TLS frame (PTX with header matrices applied, E57 with each data3D's pose applied,
// PLY, PCD, LAS).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "formats/session_index.h"

namespace hm::reg {

struct TlsReference {
  std::vector<Eigen::Vector3d> points;                  // every scan, in the tls frame [m]
  std::vector<size_t> scan_points;                      // points per scan [count]
  std::optional<Eigen::Isometry3d> guess_tls_from_map;  // initial_guess.tls_from_map
  std::vector<Eigen::Vector3d> cp_map, cp_tls;          // control-point pairs [m]
  std::vector<std::string> notes;                       // to log once (E57 images2D ignored)
};

// Throws FormatError (file, line, field) for bad YAML or a broken scan file, DataError for an
// unknown format or no points.
TlsReference ReadTlsReference(const formats::IndexedTls& tls);

// Reads the point positions of any cloud file we read (ply, pcd, las, laz, ptx, e57).
std::vector<Eigen::Vector3d> ReadCloudPositions(const std::string& path, const std::string& format);

// The map to register: map_path (register.map_path; relative to work_dir) when given, else
// W/fine/map.ply when present, else W/coarse/map.ply. Throws DataError when neither exists.
std::string MapToRegister(const std::string& map_path, const std::string& work_dir);
// A cloud file's format for ReadCloudPositions: its extension, lower case, without the dot.
std::string CloudFormat(const std::string& path);

// A 4x4 row-major text file (truth/tls_from_map.txt form). Throws DataError naming the file.
Eigen::Isometry3d ReadMatrixText(const std::string& path);
std::string MatrixText(const Eigen::Isometry3d& T);

}  // namespace hm::reg
