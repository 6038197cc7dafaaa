// The 3D view's data: the even voxel subset of a map, the map → CRS fit, and reading the
// colourized map, the coarse map, the TLS distances, stations and trajectory out of W.
#include "reports/viewer.h"

#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "formats/atomic_file.h"
#include "formats/draco_io.h"
#include "formats/ply.h"
#include "formats/stations.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "reports/viewer_data.h"
#include "stages/common/options.h"
#include "stages/metrics/metrics.h"

namespace hm::reports {
namespace fs = std::filesystem;

namespace {
// Keeps, per voxel of edge v, the point nearest the voxel's centre. Keys pack 21 bits per
// axis (2 M voxels per axis: 20 km at 1 cm).
std::vector<size_t> OnePerVoxel(const std::vector<Eigen::Vector3d>& xyz, double v) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  for (const auto& p : xyz) lo = lo.cwiseMin(p);
  std::vector<std::pair<uint64_t, size_t>> keys(xyz.size());
  std::vector<float> d2(xyz.size());
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d c = (xyz[i] - lo) / v;
    uint64_t k = 0;
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(c[a]);
      k = (k << 21) | (static_cast<uint64_t>(std::min(f, 2097151.0)) & 0x1FFFFF);
    }
    keys[i] = {k, i};
    d2[i] = float((c - c.array().floor().matrix() - Eigen::Vector3d::Constant(0.5)).squaredNorm());
  }
  std::sort(keys.begin(), keys.end());
  std::vector<size_t> kept;
  for (size_t b = 0; b < keys.size();) {
    size_t e = b, best = keys[b].second;
    for (; e < keys.size() && keys[e].first == keys[b].first; ++e) {
      if (d2[keys[e].second] < d2[best]) best = keys[e].second;
    }
    kept.push_back(best);
    b = e;
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

Eigen::Matrix<double, 10, 1> Monomials(const Eigen::Vector3d& d_m, double scale_m) {
  const Eigen::Vector3d d = d_m / scale_m;  // within [-1, 1]: a well-conditioned system
  Eigen::Matrix<double, 10, 1> m;
  m << 1, d.x(), d.y(), d.z(), d.x() * d.x(), d.x() * d.y(), d.x() * d.z(), d.y() * d.y(),
      d.y() * d.z(), d.z() * d.z();
  return m;
}
}  // namespace

std::vector<size_t> VoxelSubset(const std::vector<Eigen::Vector3d>& xyz, double voxel_m,
                                size_t max_points, double* used_voxel_m) {
  double v = voxel_m;
  std::vector<size_t> kept = OnePerVoxel(xyz, v);
  // Surfaces hold ~1/v² points per m²: the edge that meets the budget follows from the count,
  // with 5 % to spare; a few rounds at most.
  for (int round = 0; kept.size() > max_points && round < 20; ++round) {
    v *= std::max(1.05, 1.05 * std::sqrt(double(kept.size()) / double(max_points)));
    kept = OnePerVoxel(xyz, v);
  }
  if (kept.size() > max_points) kept.resize(max_points);  // 20 rounds: a degenerate cloud
  if (used_voxel_m) *used_voxel_m = v;
  return kept;
}

Eigen::Vector3d CrsFit::Apply(const Eigen::Vector3d& p_map) const {
  return offset + coeffs * Monomials(p_map - centre, scale_m);
}

CrsFit FitCrs(const std::vector<Eigen::Vector3d>& map, const std::vector<Eigen::Vector3d>& crs) {
  CrsFit f;
  if (map.empty() || map.size() != crs.size()) return f;
  Eigen::Vector3d lo = map[0], hi = map[0];
  for (const auto& p : map) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  f.centre = 0.5 * (lo + hi);
  f.scale_m = std::max(1.0, 0.5 * (hi - lo).maxCoeff());
  f.offset = crs[0];
  Eigen::Matrix<double, 10, 10> ata = Eigen::Matrix<double, 10, 10>::Zero();
  Eigen::Matrix<double, 10, 3> atb = Eigen::Matrix<double, 10, 3>::Zero();
  for (size_t i = 0; i < map.size(); ++i) {
    const auto m = Monomials(map[i] - f.centre, f.scale_m);
    ata.noalias() += m * m.transpose();
    atb.noalias() += m * (crs[i] - f.offset).transpose();
  }
  // A flat map (z constant) leaves the z terms free: a tiny ridge keeps the system solvable
  // and gives them zero.
  ata.diagonal().array() += 1e-12 * std::max(1.0, ata.diagonal().maxCoeff());
  f.coeffs = ata.ldlt().solve(atb).transpose();
  for (size_t i = 0; i < map.size(); ++i) {
    f.max_error_m = std::max(f.max_error_m, (f.Apply(map[i]) - crs[i]).norm());
  }
  return f;
}

namespace {
std::vector<Eigen::Vector3d> Take(const std::vector<Eigen::Vector3d>& v,
                                  const std::vector<size_t>& idx) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(idx.size());
  for (size_t i : idx) out.push_back(v[i]);
  return out;
}
std::vector<double> TakeField(const formats::PointCloud& c, const std::string& name,
                              const std::vector<size_t>& idx) {
  const formats::ScalarField* f = c.Find(name);
  std::vector<double> out;
  if (!f) return out;
  for (size_t i : idx) out.push_back(f->values[i]);
  return out;
}
}  // namespace

ViewerLayer LoadMapLayer(const std::string& w, const ViewerOptions& o,
                         std::vector<std::string>* notes) {
  ViewerLayer L;
  const std::string deliv = w + "/export/deliverables.json";
  const bool have_export = fs::exists(deliv) && fs::exists(w + "/export/map.ply");
  nlohmann::json dj;
  if (have_export) dj = nlohmann::json::parse(formats::ReadFile(deliv));
  L.source = have_export ? dj.value("map_source", std::string("fine"))
                         : (fs::exists(w + "/fine/map.ply") ? "fine" : "coarse");
  const std::string map_path = w + "/" + L.source + "/map.ply";
  if (!fs::exists(map_path)) return L;  // no map: the caller says so
  formats::PointCloud map = formats::ReadPly(map_path).cloud;
  L.source_points = map.size();
  const std::vector<size_t> idx = VoxelSubset(map.xyz, o.voxel_m, size_t(o.max_points), &L.voxel_m);
  L.xyz = Take(map.xyz, idx);
  L.intensity = TakeField(map, "intensity", idx);
  map = formats::PointCloud();  // the export's copy is the larger one: free this first
  if (!have_export) {
    notes->push_back("export did not run: no colours and no CRS; colour by intensity or height");
    return L;
  }
  formats::PointCloud ex = formats::ReadPly(w + "/export/map.ply").cloud;
  if (ex.size() != L.source_points) {
    throw std::runtime_error(w + "/export/map.ply: " + std::to_string(ex.size()) + " points, but " +
                             map_path + " has " + std::to_string(L.source_points) +
                             " (export keeps the map's points in order; rerun export)");
  }
  if (ex.Find("red") && ex.Find("green") && ex.Find("blue")) {
    for (const char* c : {"red", "green", "blue"}) L.rgb.push_back(TakeField(ex, c, idx));
  } else {
    notes->push_back(w + "/export/map.ply has no red/green/blue: no RGB colours");
  }
  L.colored = TakeField(ex, "colored", idx);
  if (L.intensity.empty()) L.intensity = TakeField(ex, "intensity", idx);
  if (dj.contains("crs") && dj["crs"].value("frame", "") == "utm") {
    L.crs_code = dj["crs"].value("code", "");
    Eigen::Vector3d off = Eigen::Vector3d::Zero();
    const auto& pj = dj["files"]["map.ply"];
    if (pj.contains("offset")) {
      for (int a = 0; a < 3; ++a) off[a] = pj["offset"][a].get<double>();
    }
    std::vector<Eigen::Vector3d> crs = Take(ex.xyz, idx);
    for (auto& p : crs) p += off;
    L.crs = FitCrs(L.xyz, crs);
  }
  return L;
}

void AddTlsDistances(const std::string& w, ViewerLayer* L, std::vector<std::string>* notes) {
  const std::string tls_path = w + "/register/tls_in_map.ply";
  const std::string cfg = w + "/metrics/config.yaml";
  if (!fs::exists(tls_path) || !fs::exists(cfg)) {
    notes->push_back("distance to TLS not available: " +
                     std::string(fs::exists(tls_path) ? "metrics" : "register") +
                     " did not run for this session (no " +
                     (fs::exists(tls_path) ? cfg : tls_path) + ")");
    return;
  }
  // The options metrics ran with, so the view's distances are the report's.
  metrics::MetricsOptions mo;
  YAML::Node section = formats::LoadYamlFile(cfg);
  if (section["metrics"]) section = section["metrics"];
  BindOptions("metrics", section, &mo);
  const std::vector<Eigen::Vector3d> tls = formats::ReadPly(tls_path).cloud.xyz;
  const metrics::Accuracy a = metrics::MeasureAccuracy(L->xyz, tls, mo);
  L->tls_mm.assign(L->xyz.size(), -1.0);
  for (size_t i = 0; i < L->xyz.size(); ++i) {
    if (a.inside[i] && std::isfinite(a.point_to_plane[i])) {
      L->tls_mm[i] = 1000.0 * std::abs(a.point_to_plane[i]);
    }
  }
  L->tls_max_distance_m = mo.max_distance_m;
}

ViewerLayer LoadCoarseLayer(const std::string& w, const ViewerOptions& o) {
  ViewerLayer L;
  L.source = "coarse";
  const std::string p = w + "/coarse/map.ply";
  if (!fs::exists(p)) return L;
  const formats::PointCloud c = formats::ReadPly(p).cloud;
  L.source_points = c.size();
  const std::vector<size_t> idx =
      VoxelSubset(c.xyz, o.voxel_m, size_t(o.coarse_max_points), &L.voxel_m);
  L.xyz = Take(c.xyz, idx);
  L.intensity = TakeField(c, "intensity", idx);
  return L;
}

nlohmann::json LoadStationsAndTrajectory(const std::string& w) {
  nlohmann::json j;
  j["stations"] = nlohmann::json::array();
  const std::string st = w + "/fine/stations.yaml";
  if (fs::exists(st)) {
    for (const formats::StationPoses& s : formats::ReadStations(st)) {
      const Eigen::Isometry3d& T = s.map_from_base;
      j["stations"].push_back({{"id", s.id},
                               {"xyz", {T(0, 3), T(1, 3), T(2, 3)}},
                               {"heading_deg", std::atan2(T(1, 0), T(0, 0)) * 180 / M_PI}});
    }
  }
  j["trajectory"] = nlohmann::json::array();
  const std::string tum = w + "/coarse/trajectory.tum";
  if (fs::exists(tum)) {
    const auto poses = formats::ReadTum(tum);
    const size_t step = std::max<size_t>(1, poses.size() / 20000);  // a line, not a data dump
    for (size_t i = 0; i < poses.size(); i += step) {
      const Eigen::Vector3d t = poses[i].pose.translation();
      j["trajectory"].push_back({t.x(), t.y(), t.z()});
    }
  }
  return j;
}

}  // namespace hm::reports
