// The terrestrial laser scanner reference: dense, precise tripod scans of the ROI on a
// regular angular grid, in the TLS project frame (unknown to the pipeline: tls_from_map is
// truth), written as E57 (one data3D per setup with its pose, scanner-local points) or PTX
// (grid, scanner-local points, header pose), and PLY (tls frame).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/session.h"
#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "sim/sim_options.h"

namespace hm::sim {

struct TlsResult {
  Eigen::Isometry3d tls_from_map = Eigen::Isometry3d::Identity();
  formats::TlsInfo info;  // what tls/tls.yaml lists
  size_t points = 0;      // returns over all scans
};

// scanners: scanner centres in the map frame [m]. Writes <tls_dir>/reference.e57 (tls.format
// e57) or scan_NN.ptx (ptx), and scan_NN.ply.
// clock_start_s (Unix time) dates the E57 file; its guids come from the seed (reproducible).
TlsResult SimulateTls(const Scene& scene, const RayCaster& caster,
                      const std::vector<Eigen::Vector3d>& scanners, const TlsOptions& o,
                      uint64_t seed, double clock_start_s, const std::string& tls_dir);

// 4×4 row-major text, one row per line.
std::string MatrixText(const Eigen::Isometry3d& T);

}  // namespace hm::sim
