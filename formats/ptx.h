// Leica PTX (Cyclone text export) for terrestrial reference scans: one or more scans per file,
// each a header (grid size, scanner pose, 4x4 transform) then one line per grid cell. The
// matrix convention is spelled out in docs/las-format.md ("PTX").
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/point_cloud.h"

namespace hm::formats {

// What a scan header says. PTX stores the 4x4 matrix for row vectors (p' = p * M, translation
// in the fourth row); `common_from_scan` is its transpose, the usual column-vector transform.
struct PtxScanHeader {
  int columns = 0;
  int rows = 0;
  Eigen::Vector3d scanner_position = Eigen::Vector3d::Zero();  // after registration
  Eigen::Matrix3d scanner_axes = Eigen::Matrix3d::Identity();  // row i = the scanner's axis i
  Eigen::Matrix4d common_from_scan = Eigen::Matrix4d::Identity();
};

struct PtxScanInfo {
  PtxScanHeader header;
  int header_line = 0;     // 1-based line of the column count
  size_t first_point = 0;  // index of the scan's first point in PtxData::cloud
  size_t point_count = 0;  // returns kept (missing "0 0 0" cells are skipped)
  size_t missing = 0;      // grid cells without a return
  bool has_rgb = false;
};

struct PtxData {
  // Points in the common frame (header matrix applied), float64, with fields intensity
  // (float32, as in the file, usually 0..1) and scan_index (uint16, 0-based order in the
  // file); red, green, blue (uint8) when any scan has colour, (0, 0, 0) = no colour as in PTX.
  PointCloud cloud;
  std::vector<PtxScanInfo> scans;
};

// Throws FormatError with the file and line for a bad header, a point line with the wrong
// number of values or a non-number, a scan cut short, or a file without scans.
PtxData ReadPtx(const std::string& path);

// A scan to write: a rows x columns grid in the scan's own frame, column after column (cell
// (column c, row r) at index c * rows + r), as a scanner sweeps vertical lines.
struct PtxScanGrid {
  PtxScanHeader header;
  std::vector<Eigen::Vector3d> xyz;         // rows * columns; non-finite = no return
  std::vector<float> intensity;             // rows * columns
  std::vector<std::array<uint8_t, 3>> rgb;  // empty = no colour columns; else rows * columns
};

// Writes all scans (xyz with 6 decimals = 1 um, matrices with round-trip precision) through
// AtomicFile. Missing returns are written as "0 0 0 0" (and "0 0 0" colour). Throws
// FormatError for inconsistent grid sizes or a scan point that is exactly (0, 0, 0).
void WritePtx(const std::string& path, const std::vector<PtxScanGrid>& scans);

}  // namespace hm::formats
