#include "sim/tls.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/e57.h"
#include "formats/ply.h"
#include "formats/ptx.h"
#include "sim/rng.h"
#include "stages/common/geometry.h"

namespace hm::sim {
namespace {

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

}  // namespace

std::string MatrixText(const Eigen::Isometry3d& T) {
  std::ostringstream s;
  s.precision(12);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s << (c ? " " : "") << T.matrix()(r, c);
    s << "\n";
  }
  return s.str();
}

TlsResult SimulateTls(const Scene& scene, const RayCaster& caster,
                      const std::vector<Eigen::Vector3d>& scanners, const TlsOptions& o,
                      uint64_t seed, double clock_start_s, const std::string& tls_dir) {
  TlsResult res;
  std::mt19937_64 rng(StreamSeed(seed, "tls_frame"));
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  // The TLS project frame: levelled (z up, as a surveyor's scanner compensates tilt) but at
  // an arbitrary heading and a far-away origin.
  res.tls_from_map.linear() = ExpSO3(Eigen::Vector3d(0, 0, M_PI * uni(rng)) +
                                     0.0002 * Eigen::Vector3d(uni(rng), uni(rng), 0));
  res.tls_from_map.translation() =
      Eigen::Vector3d(o.offset_m * uni(rng), o.offset_m * uni(rng), 0.1 * o.offset_m * uni(rng));
  if (o.initial_guess) {
    Eigen::Isometry3d err = Eigen::Isometry3d::Identity();
    err.linear() = ExpSO3(o.guess_rot_deg * kDeg * RandomUnit(rng));
    err.translation() = o.guess_trans_m * RandomUnit(rng);
    res.info.has_initial_guess = true;
    res.info.tls_from_map_initial = err * res.tls_from_map;
  }
  res.info.present = !scanners.empty();
  const int cols = int(std::round(360.0 / o.step_deg));
  const int rows = int(std::round((o.elevation_max_deg - o.elevation_min_deg) / o.step_deg)) + 1;
  // E57: every setup is a data3D of one file, its points in scanner coordinates, its pose
  // tls_from_scanner (as a scanner's own export); PTX: one file per setup.
  std::unique_ptr<formats::E57Writer> e57;
  if (o.format == "e57" && !scanners.empty()) {
    formats::E57WriteOptions eo;
    eo.resolution_m = o.e57_resolution_m;
    eo.library_version = "hybridmap simulate";
    eo.guid = formats::GuidFromBits(StreamSeed(seed, "tls_guid"), StreamSeed(seed, "tls_guid", 1));
    eo.creation_gps_time = formats::GpsTimeFromUnix(clock_start_s);
    e57 = std::make_unique<formats::E57Writer>(tls_dir + "/reference.e57", eo);
  }
  for (size_t s = 0; s < scanners.size(); ++s) {
    std::mt19937_64 srng(StreamSeed(seed, "tls_scan", s));
    // Each setup: its own heading, levelled to a few arc-seconds.
    Eigen::Isometry3d map_from_scanner = Eigen::Isometry3d::Identity();
    map_from_scanner.linear() =
        ExpSO3(Eigen::Vector3d(2e-5 * uni(srng), 2e-5 * uni(srng), M_PI * uni(srng)));
    map_from_scanner.translation() = scanners[s];
    const Eigen::Isometry3d tls_from_scanner = res.tls_from_map * map_from_scanner;
    std::vector<Eigen::Vector3d> local(size_t(rows) * cols, Eigen::Vector3d::Zero());
    std::vector<double> refl(local.size(), 0.0);
    std::vector<char> valid(local.size(), 0);
#pragma omp parallel for schedule(dynamic, 4)
    for (int c = 0; c < cols; ++c) {
      std::mt19937_64 crng(StreamSeed(seed, "tls_col", s * 100000 + c));
      std::normal_distribution<double> n(0.0, 1.0);
      for (int r = 0; r < rows; ++r) {
        const double na = n(crng), ne = n(crng), nr = n(crng);
        const double az = c * o.step_deg * kDeg, el = (o.elevation_max_deg - r * o.step_deg) * kDeg;
        const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
        const double sa = o.angle_sigma_deg * kDeg;
        const Eigen::Vector3d d_true = Eigen::Vector3d(
            std::cos(el + sa * ne) * std::cos(az + sa * na),
            std::cos(el + sa * ne) * std::sin(az + sa * na), std::sin(el + sa * ne));
        Hit h;
        if (!caster.Cast(map_from_scanner.translation(), map_from_scanner.linear() * d_true, &h))
          continue;
        const size_t i = size_t(c) * rows + r;  // PTX order: column after column
        local[i] = (h.range + o.range_sigma_m * nr) * d;
        const double cos_i = std::abs(h.normal.dot(map_from_scanner.linear() * d_true));
        refl[i] = scene.materials[scene.face_material[h.face]].retro
                      ? 1.0
                      : scene.Nir(h.face, h.point) * cos_i;
        valid[i] = 1;
      }
    }
    char base[32];
    std::snprintf(base, sizeof base, "scan_%02d", int(s) + 1);
    // PTX (formats/ptx.h): the grid in scanner coordinates, column after column, with the
    // header pose tls_from_scanner; NaN marks a cell without a return.
    formats::PtxScanGrid grid;
    grid.header.columns = cols;
    grid.header.rows = rows;
    grid.header.scanner_position = tls_from_scanner.translation();
    grid.header.scanner_axes = tls_from_scanner.linear().transpose();  // row i = axis i
    grid.header.common_from_scan = tls_from_scanner.matrix();
    grid.xyz.resize(local.size());
    grid.intensity.resize(local.size());
    for (size_t i = 0; i < local.size(); ++i) {
      grid.xyz[i] = valid[i] ? local[i] : Eigen::Vector3d::Constant(std::nan(""));
      grid.intensity[i] = float(refl[i]);
    }
    if (e57) {
      formats::E57ScanData d;
      d.name = base;
      d.guid = formats::GuidFromBits(StreamSeed(seed, "tls_scan_guid", s),
                                     StreamSeed(seed, "tls_scan_guid", s + 1000));
      d.sensor_model = "hybridmap simulated TLS";
      d.file_from_scan = tls_from_scanner;
      for (size_t i = 0; i < local.size(); ++i) {
        if (!valid[i]) continue;
        d.xyz.push_back(local[i]);
        d.intensity.push_back(float(std::clamp(refl[i], 0.0, 1.0)));
      }
      e57->AddScan(d);
    } else {
      formats::WritePtx(tls_dir + "/" + base + ".ptx", {grid});
      res.info.scans.push_back(formats::TlsScan{std::string(base) + ".ptx", "ptx"});
    }
    formats::PointCloud ply;
    ply.AddField("intensity", formats::ScalarType::kFloat32);
    std::vector<double> inten;
    for (size_t i = 0; i < local.size(); ++i) {
      if (!valid[i]) continue;
      ply.xyz.push_back(tls_from_scanner * local[i]);
      inten.push_back(refl[i]);
    }
    ply.fields[0].values = inten;
    // Coordinates far from the origin need float64 to keep the scanner's millimetres.
    ply.position_type = formats::ScalarType::kFloat64;
    formats::WritePly(tls_dir + "/" + base + ".ply", ply);
    res.points += ply.size();
    // tls.yaml lists the E57 or PTX (the scanner's own export); the PLY is the same points in
    // the tls frame, for viewers.
  }
  if (e57) {
    e57->Close();
    res.info.scans.push_back(formats::TlsScan{"reference.e57", "e57"});
  }
  return res;
}

}  // namespace hm::sim
