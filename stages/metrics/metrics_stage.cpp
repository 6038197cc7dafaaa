// The metrics stage adapter: which maps and references, metrics.json and the CSVs.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/las.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "stages/fine/fine.h"
#include "stages/metrics/metrics.h"

namespace hm::metrics {
namespace fs = std::filesystem;

void MetricsOptions::Bind(OptionBinder& b) {
  b.String("fine_map_path", &fine_map_path,
           "Fine map (PLY/PCD/LAS); empty = W/fine/map.ply when present; relative to the work dir");
  b.String("coarse_map_path", &coarse_map_path,
           "Coarse map; empty = W/coarse/map.ply when present; relative to the work dir");
  b.Double("plane_radius_m", &plane_radius_m, "m", "Neighbourhood radius of the local planes", 0.01,
           10);
  b.Double("plane_spacing_m", &plane_spacing_m, "m", "One plane centre per voxel of this edge",
           0.01, 100);
  b.Int("min_plane_points", &min_plane_points, "", "Fewest points of a cloud in a plane", 5,
        1000000);
  b.Double("max_planarity_ratio", &max_planarity_ratio, "",
           "Reference lambda3/lambda2 above this: not a plane", 0, 1);
  b.Double("min_spread_ratio", &min_spread_ratio, "",
           "Reference lambda2/lambda1 below this: a strip, not a plane", 0, 1);
  b.Int("surface_neighbors", &surface_neighbors, "",
        "Reference points fitted to the local surface for point-to-plane", 3, 1000);
  b.Double("max_distance_m", &max_distance_m, "m",
           "Accuracy: map points farther than this from the reference are excluded", 1e-4, 100);
  b.Double("roi_margin_m", &roi_margin_m, "m",
           "coarse_roi: the coarse map inside the ROI grown by this (as fine.roi_margin_m)", 0, 10);
  b.Double("error_grid_cell_m", &error_grid_cell_m, "m",
           "Cell of the top-view error grid (error_grid_<map>.csv, the report's heat map)", 0.01,
           100);
  b.Double("error_histogram_bin_m", &error_histogram_bin_m, "m",
           "Bin of the |error| histogram (error_histogram_<map>.csv)", 1e-5, 1);
  b.Int("accuracy_max_points", &accuracy_max_points, "",
        "Accuracy: measure at most this many points of each map, at a regular stride (0 = all)", 0,
        2000000000);
  b.Int("num_threads", &num_threads, "", "Threads", 1, 256);
}

bool MetricsOptions::Check(std::string* why) const {
  if (plane_spacing_m < plane_radius_m) {
    *why = "plane_spacing_m must be at least plane_radius_m (planes must not overlap)";
    return false;
  }
  return true;
}

namespace {

Points ReadPoints(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") return formats::ReadPly(path).cloud.xyz;
  if (ext == ".pcd") return formats::ReadPcd(path).xyz;
  if (ext == ".las" || ext == ".laz") return formats::ReadLas(path).cloud.xyz;
  throw DataError(path + ": unsupported map format (ply, pcd, las, laz)");
}

std::string Resolve(const std::string& opt, const std::string& dflt, RunContext& ctx) {
  if (!opt.empty()) {
    const fs::path p(opt);
    const std::string s = p.is_absolute() ? p.string() : ctx.WorkPath(opt);
    if (!fs::exists(s)) throw DataError("metrics: map " + s + " does not exist");
    return s;
  }
  return fs::exists(ctx.WorkPath(dflt)) ? ctx.WorkPath(dflt) : "";
}

// The ROI of W/ingest/session.yaml (absent when the file or its roi is missing).
formats::Roi SessionRoi(RunContext& ctx) {
  const std::string path = ctx.WorkPath("ingest/session.yaml");
  if (!fs::exists(path)) return {};
  formats::Diagnostics diag;
  const formats::SessionMeta meta = formats::SessionMetaFromYaml(YAML::LoadFile(path), path, &diag);
  if (!diag.ok()) throw DataError(diag.problems().front().ToString());
  ctx.AddInput(path);
  return meta.roi;
}

nlohmann::json StatsJson(const Stats& s, double unit) {
  return {{"n", s.n},
          {"mean", unit * s.mean},
          {"mean_abs", unit * s.mean_abs},
          {"sigma", unit * s.sigma},
          {"rmse", unit * s.rmse},
          {"min", unit * s.min},
          {"q1", unit * s.q1},
          {"median", unit * s.median},
          {"q3", unit * s.q3},
          {"p90", unit * s.p90},
          {"p95", unit * s.p95},
          {"max", unit * s.max}};
}

// Accuracy of one map against one point reference: inside-overlap statistics in mm.
nlohmann::json AccuracyJson(const Accuracy& a, std::ostringstream* csv, const std::string& tag) {
  std::vector<double> c2c, p2p, ax[3];
  size_t inside = 0;
  for (size_t i = 0; i < a.c2c.size(); ++i) {
    if (!a.inside[i]) continue;
    ++inside;
    c2c.push_back(a.c2c[i]);
    p2p.push_back(a.point_to_plane[i]);
    for (int k = 0; k < 3; ++k) ax[k].push_back(a.c2c_axis[i](k));
  }
  const Stats sc = Summarize(c2c), sp = Summarize(p2p);
  nlohmann::json j;
  j["points"] = a.c2c.size();
  j["inside"] = inside;
  j["overlap"] = a.c2c.empty() ? 0.0 : double(inside) / double(a.c2c.size());
  j["c2c_mm"] = StatsJson(sc, 1000);
  j["point_to_plane_mm"] = StatsJson(sp, 1000);
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) j["c2c_axis_mm"][names[k]] = StatsJson(Summarize(ax[k]), 1000);
  *csv << tag << ",c2c," << sc.n << "," << 1000 * sc.mean << "," << 1000 * sc.sigma << ","
       << 1000 * sc.rmse << "," << 1000 * sc.p95 << "\n";
  *csv << tag << ",point_to_plane_abs," << sp.n << "," << 1000 * sp.mean_abs << ","
       << 1000 * sp.sigma << "," << 1000 * sp.rmse << ","
       << 1000 * Summarize([&] {
                   std::vector<double> v;
                   for (double x : p2p) v.push_back(std::abs(x));
                   return v;
                 }())
                     .p95
       << "\n";
  return j;
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const MetricsOptions&>(base);
  const std::string index_path = ctx.WorkPath("ingest/index.json");
  const formats::SessionIndex index = formats::ReadSessionIndex(index_path);
  ctx.AddInput(index_path);
  struct Map {
    std::string name, path;
    Points points;
  };
  std::vector<Map> maps;
  for (const auto& [name, opt, dflt] : {std::tuple<std::string, std::string, std::string>{
                                            "coarse", o.coarse_map_path, "coarse/map.ply"},
                                        {"fine", o.fine_map_path, "fine/map.ply"}}) {
    const std::string p = Resolve(opt, dflt, ctx);
    if (p.empty()) continue;
    maps.push_back({name, p, ReadPoints(p)});
    ctx.AddInput(p);
    ctx.log().info("{} map: {} ({} points)", name, p, maps.back().points.size());
  }
  // The coarse map cropped to the session's ROI: the region the fine map covers, so that the
  // accuracy figures of the two maps are of the same surfaces.
  const formats::Roi roi = SessionRoi(ctx);
  if (roi.present && !maps.empty() && maps.front().name == "coarse") {
    Map crop{"coarse_roi", maps.front().path, {}};
    for (const auto& p : maps.front().points) {
      if (fine::InRoi(roi, p, o.roi_margin_m)) crop.points.push_back(p);
    }
    ctx.log().info("coarse map inside the ROI: {} points", crop.points.size());
    if (!crop.points.empty()) maps.insert(maps.begin() + 1, std::move(crop));
  }
  if (maps.empty()) {
    throw DataError("metrics: no map to measure: neither " + ctx.WorkPath("fine/map.ply") +
                    " nor " + ctx.WorkPath("coarse/map.ply") + " exists");
  }
  Points tls;
  const std::string tls_path = ctx.WorkPath("register/tls_in_map.ply");
  if (fs::exists(tls_path)) {
    tls = formats::ReadPly(tls_path).cloud.xyz;
    ctx.AddInput(tls_path);
  } else {
    ctx.log().warn("no registered TLS ({}): accuracy vs TLS not measured", tls_path);
  }

  nlohmann::json out;
  out["schema"] = "hybridmap.metrics/1";
  auto& mt = ctx.metrics();
  // Precision: plane centres from the TLS when registered, else the last (best) map.
  const Points& ref = !tls.empty() ? tls : maps.back().points;
  const Points centres = PlaneCentres(ref, o);
  out["precision"]["reference"] = !tls.empty() ? "tls" : maps.back().name;
  out["precision"]["candidate_planes"] = centres.size();
  std::vector<std::vector<double>> th;
  for (const auto& m : maps) th.push_back(PlaneThickness(m.points, centres, o));
  // Surface accuracy on the same planes (where the map puts the surface, noise averaged).
  std::vector<std::vector<double>> off;
  if (!tls.empty()) {
    for (const auto& m : maps) off.push_back(PlaneOffsets(m.points, tls, centres, o));
  }
  std::ostringstream planes;
  planes << "x_m,y_m,z_m";
  for (const auto& m : maps) planes << "," << m.name << "_thickness_mm";
  for (size_t k = 0; k < off.size(); ++k) planes << "," << maps[k].name << "_offset_mm";
  planes << "\n";
  std::vector<std::vector<double>> common(maps.size()), common_off(off.size());
  for (size_t i = 0; i < centres.size(); ++i) {
    bool all = true;
    for (const auto& t : th) all = all && std::isfinite(t[i]);
    if (!all) continue;  // the same planes for every map
    planes << centres[i].x() << "," << centres[i].y() << "," << centres[i].z();
    for (size_t k = 0; k < maps.size(); ++k) {
      planes << "," << 1000 * th[k][i];
      common[k].push_back(th[k][i]);
    }
    for (size_t k = 0; k < off.size(); ++k) {
      planes << "," << 1000 * off[k][i];
      common_off[k].push_back(std::abs(off[k][i]));
    }
    planes << "\n";
  }
  for (size_t k = 0; k < maps.size(); ++k) {
    const Stats s = Summarize(common[k]);
    out["precision"][maps[k].name] = StatsJson(s, 1000);
    mt[maps[k].name + "_precision_median_mm"] = 1000 * s.median;
    mt[maps[k].name + "_precision_planes"] = s.n;
    ctx.log().info("{} precision: {} planes, median 4sqrt(l3) {:.2f} mm", maps[k].name, s.n,
                   1000 * s.median);
  }

  std::ostringstream acc;
  acc << "map,reference,measure,n,mean_mm,sigma_mm,rmse_mm,p95_mm\n";
  for (size_t k = 0; k < off.size(); ++k) {
    const Stats s = Summarize(common_off[k]);
    out["accuracy"][maps[k].name]["tls_surface_offset_mm"] = StatsJson(s, 1000);
    mt[maps[k].name + "_surface_accuracy_mean_abs_mm"] = 1000 * s.mean;
    acc << maps[k].name << ",tls,surface_offset_abs," << s.n << "," << 1000 * s.mean << ","
        << 1000 * s.sigma << "," << 1000 * s.rmse << "," << 1000 * s.p95 << "\n";
    ctx.log().info("{} vs TLS: surface offset mean |d| {:.2f} mm on {} planes", maps[k].name,
                   1000 * s.mean, s.n);
  }
  for (const auto& full : maps) {
    // Every k-th point: statistics of millions of points do not move with more of them, and a
    // fine map holds tens of millions (the demo: 29 M).
    Map m{full.name, full.path, {}};
    const size_t stride =
        o.accuracy_max_points > 0
            ? std::max<size_t>(1, (full.points.size() + size_t(o.accuracy_max_points) - 1) /
                                      size_t(o.accuracy_max_points))
            : 1;
    for (size_t i = 0; i < full.points.size(); i += stride) m.points.push_back(full.points[i]);
    if (stride > 1) {
      ctx.log().info("{} accuracy: every {}th point ({} of {})", m.name, stride, m.points.size(),
                     full.points.size());
    }
    if (!tls.empty()) {
      std::ostringstream rows;
      const Accuracy a = MeasureAccuracy(m.points, tls, o);
      const nlohmann::json j = AccuracyJson(a, &rows, "tls");
      for (const auto& [file, text] :
           {std::pair<std::string, std::string>{"error_grid_" + m.name + ".csv",
                                                ErrorGridCsv(m.points, a, o.error_grid_cell_m)},
            {"error_histogram_" + m.name + ".csv",
             ErrorHistogramCsv(a, o.max_distance_m, o.error_histogram_bin_m)}}) {
        formats::WriteFileAtomic(ctx.StagePath(file), text);
        ctx.AddOutput(ctx.StagePath(file));
      }
      out["accuracy"][m.name]["tls"] = j;
      std::istringstream in(rows.str());
      for (std::string line; std::getline(in, line);) acc << m.name << "," << line << "\n";
      mt[m.name + "_accuracy_mean_abs_mm"] = j["point_to_plane_mm"]["mean_abs"];
      mt[m.name + "_c2c_mean_mm"] = j["c2c_mm"]["mean"];
      ctx.log().info("{} vs TLS: point-to-plane mean |d| {:.2f} mm, C2C mean {:.2f} mm", m.name,
                     j["point_to_plane_mm"]["mean_abs"].get<double>(),
                     j["c2c_mm"]["mean"].get<double>());
    }
    const std::string mesh = index.truth_dir + "/scene.ply";
    if (index.has_truth && fs::exists(mesh)) {
      const formats::PlyData ply = formats::ReadPly(mesh);
      if (m.name == maps.front().name) ctx.AddInput(mesh);
      std::vector<double> sd =
          SignedMeshDistances(ply.mesh.vertices.empty() ? ply.cloud.xyz : ply.mesh.vertices,
                              ply.mesh.faces, m.points, o.num_threads);
      sd.erase(std::remove_if(sd.begin(), sd.end(),
                              [&](double x) { return std::abs(x) > o.max_distance_m; }),
               sd.end());
      std::vector<double> d(sd.size());
      std::transform(sd.begin(), sd.end(), d.begin(), [](double x) { return std::abs(x); });
      const Stats s = Summarize(d), ss = Summarize(sd);
      out["accuracy"][m.name]["truth_mesh"] = {{"inside", s.n},
                                               {"distance_mm", StatsJson(s, 1000)},
                                               {"signed_distance_mm", StatsJson(ss, 1000)}};
      acc << m.name << ",truth_mesh,distance," << s.n << "," << 1000 * s.mean << ","
          << 1000 * s.sigma << "," << 1000 * s.rmse << "," << 1000 * s.p95 << "\n";
      acc << m.name << ",truth_mesh,signed_distance," << ss.n << "," << 1000 * ss.mean << ","
          << 1000 * ss.sigma << "," << 1000 * ss.rmse << "," << 1000 * ss.p95 << "\n";
      mt[m.name + "_truth_mesh_mean_mm"] = 1000 * s.mean;
      mt[m.name + "_truth_mesh_signed_mean_mm"] = 1000 * ss.mean;
      mt[m.name + "_truth_mesh_signed_sigma_mm"] = 1000 * ss.sigma;
      ctx.log().info("{} vs true mesh: signed mean {:.2f} mm, sigma {:.2f} mm ({} points)", m.name,
                     1000 * ss.mean, 1000 * ss.sigma, ss.n);
    }
  }

  // Calibration: what calibrate measured (its projection error, paper eq. 10).
  const std::string calib = ctx.WorkPath("calibrate/manifest.json");
  if (fs::exists(calib)) {
    const auto cj = nlohmann::json::parse(formats::ReadFile(calib));
    ctx.AddInput(calib);
    if (cj.contains("metrics") && cj["metrics"].contains("projection_error_px")) {
      out["calibration"]["projection_error_px"] = cj["metrics"]["projection_error_px"];
      mt["projection_error_px"] = cj["metrics"]["projection_error_px"];
    }
  }

  formats::WriteFileAtomic(ctx.StagePath("planes.csv"), planes.str());
  formats::WriteFileAtomic(ctx.StagePath("accuracy.csv"), acc.str());
  formats::WriteFileAtomic(ctx.StagePath("metrics.json"), out.dump(2) + "\n");
  for (const char* f : {"planes.csv", "accuracy.csv", "metrics.json"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
}

}  // namespace

const StageDef& MetricsStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "metrics";
    d.info.summary = "Precision (plane thickness), accuracy vs TLS and truth, calibration error";
    d.info.doc =
        "Measures the coarse and fine maps (W/coarse/map.ply, W/fine/map.ply or the configured "
        "paths): precision as the plane thickness 4*sqrt(lambda3) of local planes found planar "
        "in the registered TLS (the same planes for every map); accuracy as C2C and "
        "point-to-plane distances to W/register/tls_in_map.ply and, with truth, to the true "
        "mesh; the calibration's projection error. Writes W/metrics/metrics.json "
        "(docs/metrics.md), planes.csv, accuracy.csv and the manifest.";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<MetricsOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::metrics
