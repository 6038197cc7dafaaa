// Writers of W/fine/: stations.yaml (FRAMES.md schema), the edge table, slice pictures, and
// the pose errors against truth/stations.yaml.
#include "stages/fine/outputs.h"

#include <cmath>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/stations.h"
#include "stages/common/cell_raster.h"
#include "stages/common/geometry.h"

namespace hm::fine {

void WriteStationsYaml(const std::string& path, const std::vector<StationIn>& stations,
                       const std::vector<ScanIn>& scans, const FineResult& r) {
  std::vector<formats::StationPoses> out(stations.size());
  for (size_t b = 0; b < stations.size(); ++b) {
    out[b].id = stations[b].id;
    out[b].map_from_base = r.map_from_base[b];
    for (size_t k = 0; k < scans.size(); ++k) {
      if (scans[k].station != static_cast<int>(b)) continue;
      out[b].states.push_back(
          {scans[k].state, r.pitch_deg[k], r.yaw_deg[k], r.map_from_lidar[k], 0});
    }
  }
  formats::WriteStations(path, out);
}

namespace {
const char* KindName(EdgeKind k) {
  return k == EdgeKind::kIntra ? "intra" : k == EdgeKind::kInter ? "inter" : "map";
}
std::string ScanName(const std::vector<StationIn>& st, const std::vector<ScanIn>& scans, int i) {
  if (i < 0) return "coarse_map";
  const ScanIn& s = scans[static_cast<size_t>(i)];
  return st[static_cast<size_t>(s.station)].id + ":" + std::to_string(s.state);
}
}  // namespace

void WriteEdgesCsv(const std::string& path, const std::vector<StationIn>& stations,
                   const std::vector<ScanIn>& scans, const std::vector<Edge>& edges) {
  std::ostringstream os;
  os << "kind,target,source,converged,inliers,rms_mm,residual_deg,residual_mm,rejected,reason\n";
  for (const Edge& e : edges) {
    os << KindName(e.kind) << ',' << ScanName(stations, scans, e.target) << ','
       << ScanName(stations, scans, e.source) << ',' << (e.converged ? 1 : 0) << ','
       << e.num_inliers << ',' << std::sqrt(e.fitness) * 1e3 << ',' << e.residual_deg << ','
       << e.residual_m * 1e3 << ',' << (e.rejected ? 1 : 0) << ",\"" << e.reject_reason << "\"\n";
  }
  formats::WriteFileAtomic(path, os.str());
}

void WriteSliceSvg(const std::string& path, const std::string& title,
                   const std::vector<ScanIn>& scans, const std::vector<Eigen::Isometry3d>& poses,
                   double z, double thickness) {
  std::vector<std::pair<Eigen::Vector3d, size_t>> pts;
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (size_t k = 0; k < scans.size(); ++k) {
    for (const auto& p : scans[k].points) {
      const Eigen::Vector3d q = poses[k] * p;
      if (std::abs(q.z() - z) > 0.5 * thickness) continue;
      pts.emplace_back(q, k);
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
    }
  }
  const double px_per_m = 80.0;  // 1.25 cm per pixel: a 1 cm misregistration is visible
  const Eigen::Vector2d size = pts.empty() ? Eigen::Vector2d(1, 1) : Eigen::Vector2d(hi - lo);
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size.x() * px_per_m + 20
     << "\" height=\"" << size.y() * px_per_m + 40 << "\">\n<text x=\"10\" y=\"20\">" << title
     << " (slice z = " << z << " m, colour = scan)</text>\n";
  // One pixel per 1/px_per_m cell, coloured by its last scan (as the drawing order of the
  // circles this replaced): an embedded PNG, not 10^5 SVG elements.
  CellRaster raster(lo, hi, 1.0 / px_per_m, lo);
  for (const auto& [q, k] : pts) {
    // HSL(hue, 80 %, 40 %) to RGB.
    const double hue = 6.0 * static_cast<double>(k) / static_cast<double>(scans.size());
    const double c = (1 - std::abs(2 * 0.4 - 1)) * 0.8,
                 x = c * (1 - std::abs(std::fmod(hue, 2) - 1));
    const double m = 0.4 - c / 2;
    const int sector = static_cast<int>(hue) % 6;
    const double r1[6] = {c, x, 0, 0, x, c}, g1[6] = {x, c, c, x, 0, 0}, b1[6] = {0, 0, x, c, c, x};
    raster.Paint(q.x(), q.y(), uint8_t(255 * (r1[sector] + m)), uint8_t(255 * (g1[sector] + m)),
                 uint8_t(255 * (b1[sector] + m)));
  }
  os << "<g transform=\"translate(10,30)\">" << raster.SvgImage(lo.x(), hi.y(), px_per_m)
     << "</g>\n";
  os << "</svg>\n";
  formats::WriteFileAtomic(path, os.str());
}

nlohmann::json PoseErrors(const std::string& truth_path, const std::vector<StationIn>& stations,
                          const std::vector<ScanIn>& scans, const FineResult& r) {
  const std::vector<formats::StationPoses> truth = formats::ReadStations(truth_path);
  nlohmann::json j, per_scan = nlohmann::json::array(), per_station = nlohmann::json::array();
  double max_scan_deg = 0, max_scan_mm = 0, max_st_deg = 0, max_st_mm = 0;
  double max_init_deg = 0, max_init_mm = 0;
  for (const formats::StationPoses& st : truth) {
    const std::string& id = st.id;
    size_t b = 0;
    while (b < stations.size() && stations[b].id != id) ++b;
    if (b == stations.size()) continue;
    const Eigen::Isometry3d& tb = st.map_from_base;
    const double sd = RotationAngle(tb, r.map_from_base[b]) * 180 / M_PI;
    const double sm = TranslationDistance(tb, r.map_from_base[b]) * 1e3;
    per_station.push_back({{"id", id}, {"rot_deg", sd}, {"trans_mm", sm}});
    max_st_deg = std::max(max_st_deg, sd);
    max_st_mm = std::max(max_st_mm, sm);
    for (const formats::StationStatePose& s : st.states) {
      const int state = s.state;
      for (size_t k = 0; k < scans.size(); ++k) {
        if (scans[k].station != static_cast<int>(b) || scans[k].state != state) continue;
        const Eigen::Isometry3d& tl = s.map_from_lidar;
        const double d = RotationAngle(tl, r.map_from_lidar[k]) * 180 / M_PI;
        const double m = TranslationDistance(tl, r.map_from_lidar[k]) * 1e3;
        const double d0 = RotationAngle(tl, r.map_from_lidar_init[k]) * 180 / M_PI;
        const double m0 = TranslationDistance(tl, r.map_from_lidar_init[k]) * 1e3;
        per_scan.push_back({{"station", id},
                            {"state", state},
                            {"rot_deg", d},
                            {"trans_mm", m},
                            {"initial_rot_deg", d0},
                            {"initial_trans_mm", m0}});
        max_scan_deg = std::max(max_scan_deg, d);
        max_scan_mm = std::max(max_scan_mm, m);
        max_init_deg = std::max(max_init_deg, d0);
        max_init_mm = std::max(max_init_mm, m0);
      }
    }
  }
  j["scans"] = per_scan;
  j["stations"] = per_station;
  j["max_scan_rot_deg"] = max_scan_deg;
  j["max_scan_trans_mm"] = max_scan_mm;
  j["max_station_rot_deg"] = max_st_deg;
  j["max_station_trans_mm"] = max_st_mm;
  j["max_initial_scan_rot_deg"] = max_init_deg;
  j["max_initial_scan_trans_mm"] = max_init_mm;
  return j;
}

}  // namespace hm::fine
