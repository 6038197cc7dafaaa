#include "stages/export/scans_e57.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "formats/e57.h"

namespace hm::exporter {

Eigen::Isometry3d OutputFromScan(const Georeferencer& geo,
                                 const Eigen::Isometry3d& map_from_lidar) {
  if (!geo.georeferenced()) return map_from_lidar;
  // Central differences over +-1 m: the map -> UTM map is smooth at that scale (its
  // curvature moves a point by ~1e-7 m over a metre).
  const Eigen::Vector3d o = map_from_lidar.translation();
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    J.col(k) = 0.5 * (geo.Apply(o + e) - geo.Apply(o - e));
  }
  // The nearest rotation (polar decomposition): the grid scale factor is not a rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R * map_from_lidar.linear();
  T.translation() = geo.Apply(o);
  return T;
}

nlohmann::json WriteScansE57(const std::string& path, const ExportCloud& c, const CrsInfo& crs,
                             double resolution_m, double las_intensity_scale) {
  // Points of each scan in cloud order (one pass to count, one to fill).
  std::vector<size_t> counts(c.scans.size(), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.scan_id[i] >= c.scans.size()) {
      throw std::runtime_error(path + ": point " + std::to_string(i) + " has scan id " +
                               std::to_string(c.scan_id[i]) + " but the map has " +
                               std::to_string(c.scans.size()) + " scans");
    }
    ++counts[c.scan_id[i]];
  }
  // Deliverables are reproducible (the same inputs give the same bytes): the guids come from a
  // hash of the points (FNV-1a over positions and scan ids) instead of random UUIDs, and
  // creationDateTime is the acquisition start (the earliest point time, session clock = Unix
  // time) instead of the wall clock.
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  double t0 = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < c.size(); ++i) {
    mix(c.xyz[i].data(), 3 * sizeof(double));
    mix(&c.scan_id[i], sizeof(uint32_t));
    if (std::isfinite(c.time[i])) t0 = std::min(t0, c.time[i]);
  }
  formats::E57WriteOptions o;
  o.guid = formats::GuidFromBits(h, h * 0x9E3779B97F4A7C15ull + 1);
  if (std::isfinite(t0)) o.creation_gps_time = formats::GpsTimeFromUnix(t0);
  o.resolution_m = resolution_m;
  o.coordinate_metadata = crs.wkt;
  o.library_version = "hybridmap export";
  formats::E57Writer w(path, o);
  nlohmann::json scans = nlohmann::json::array();
  for (size_t s = 0; s < c.scans.size(); ++s) {
    formats::E57ScanData d;
    d.name = c.scans[s].name;
    d.sensor_vendor = "Livox";
    d.sensor_model = "Mid-360 on a two-axis gimbal (hybridmap fine scan)";
    d.sensor_software = "hybridmap";
    d.file_from_scan = c.scans[s].output_from_scan;
    d.guid = formats::GuidFromBits(h + s + 1, (h ^ 0xA5A5A5A5A5A5A5A5ull) + s);
    const Eigen::Isometry3d scan_from_output = d.file_from_scan.inverse();
    d.xyz.reserve(counts[s]);
    d.intensity.reserve(counts[s]);
    d.rgb.reserve(counts[s]);
    d.time.reserve(counts[s]);
    for (size_t i = 0; i < c.size(); ++i) {
      if (c.scan_id[i] != s) continue;
      d.xyz.push_back(scan_from_output * c.xyz[i]);
      // Normalized as LAS stores it (intensity x scale / 65535), so both files agree.
      const double li =
          std::clamp(std::round(double(c.intensity[i]) * las_intensity_scale), 0.0, 65535.0);
      d.intensity.push_back(float(li / 65535.0));
      d.rgb.push_back({c.rgb[3 * i], c.rgb[3 * i + 1], c.rgb[3 * i + 2]});
      d.time.push_back(c.time[i]);
    }
    w.AddScan(d);
    scans.push_back({{"name", d.name}, {"points", counts[s]}});
  }
  const uint64_t bytes = w.Close();
  return {{"data3d", scans},
          {"coordinates", "cartesian ScaledInteger in each scan's frame, pose applied to read"},
          {"resolution_m", resolution_m},
          {"intensity", "LAS intensity / 65535"},
          {"bytes", bytes}};
}

}  // namespace hm::exporter
