// W/report/viewer.html: the maps of the view as Draco (inlined as base64), a JSON block with
// what the script needs (frame, CRS fit, stations, trajectory, notes), three.js, Draco's decoder
// and the viewer's script, all inline: the page opens from file:// with no request.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "formats/atomic_file.h"
#include "formats/draco_io.h"
#include "reports/html.h"
#include "reports/viewer.h"
#include "reports/viewer_data.h"
#include "stages/common/stage.h"

namespace hm::reports {
namespace fs = std::filesystem;

namespace {

formats::DracoSummary WriteLayer(const ViewerLayer& L, const std::string& path,
                                 const Eigen::Vector3d& origin, const ViewerOptions& o) {
  formats::PointCloud c;
  c.xyz = L.xyz;
  auto add = [&](const std::string& name, formats::ScalarType t, const std::vector<double>& v) {
    if (v.size() != c.size()) return;
    c.AddField(name, t).values = v;
  };
  if (L.rgb.size() == 3) {
    add("red", formats::ScalarType::kUInt8, L.rgb[0]);
    add("green", formats::ScalarType::kUInt8, L.rgb[1]);
    add("blue", formats::ScalarType::kUInt8, L.rgb[2]);
  }
  add("colored", formats::ScalarType::kUInt8, L.colored);
  // Integers, not floats: Draco predicts and entropy-codes integer attributes but stores float
  // ones raw (8 bytes a point for these two). Intensity is the Mid-360's 0..255 reflectivity;
  // the TLS distance in 0.1 mm steps, 65535 where there is none.
  std::vector<double> inten, tls;
  for (double v : L.intensity) inten.push_back(std::clamp(std::round(v), 0.0, 255.0));
  for (double v : L.tls_mm) tls.push_back(v < 0 ? 65535.0 : std::min(65534.0, std::round(10 * v)));
  add("intensity", formats::ScalarType::kUInt8, inten);
  add("tls_distance_dmm", formats::ScalarType::kUInt16, tls);
  formats::DracoWriteOptions d;
  d.max_position_error = o.max_error_m;
  d.offset = origin;  // one origin for every layer: the script adds it back for coordinates
  return formats::WriteDraco(path, c, d);
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json LayerJson(const ViewerLayer& L, const formats::DracoSummary& s) {
  nlohmann::json a = nlohmann::json::array();
  if (L.rgb.size() == 3) a.push_back("rgb");
  if (!L.intensity.empty()) a.push_back("intensity");
  a.push_back("height");
  if (!L.tls_mm.empty()) a.push_back("tls_distance");
  return {{"source", L.source},
          {"points", L.xyz.size()},
          {"source_points", L.source_points},
          {"voxel_m", L.voxel_m},
          {"attributes", a},
          {"draco_bytes", s.bytes},
          {"position_error_bound_m", s.position_error_bound}};
}

// JSON inside <script>: "</" would end the element.
std::string ScriptJson(const nlohmann::json& j) {
  std::string s = j.dump();
  for (size_t p = 0; (p = s.find("</", p)) != std::string::npos; p += 3) s.replace(p, 2, "<\\/");
  return s;
}

std::string Block(const std::string& id, const std::string& type, const std::string& body) {
  return "<script type=\"" + type + "\" id=\"" + id + "\">" + body + "</script>\n";
}

}  // namespace

nlohmann::json WriteViewer(const ViewerOptions& o, const std::string& w,
                           const std::string& session_id, spdlog::logger* log) {
  nlohmann::json info = {{"written", false}};
  if (!o.enabled) {
    info["reason"] = "report.viewer is false";
    return info;
  }
  std::vector<std::string> notes;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  ViewerLayer map = LoadMapLayer(w, o, &notes);
  if (map.xyz.empty()) {
    info["reason"] = "no map: neither " + w + "/fine/map.ply nor " + w + "/coarse/map.ply";
    return info;
  }
  if (log) {
    log->info("viewer: {} of {} points of the {} map (voxel {:.3f} m), {:.1f} s", map.xyz.size(),
              map.source_points, map.source, map.voxel_m, since());
  }
  AddTlsDistances(w, &map, &notes);
  if (log) log->info("viewer: distances to the TLS, {:.1f} s", since());
  ViewerLayer coarse;
  if (map.source != "coarse") coarse = LoadCoarseLayer(w, o);
  if (map.crs_code.empty()) notes.push_back("no georeference: coordinates are in the map frame");

  Eigen::Vector3d lo = map.xyz[0];
  for (const auto& p : map.xyz) lo = lo.cwiseMin(p);
  const Eigen::Vector3d origin = lo.array().floor().matrix();
  const std::string dir = w + "/report/";
  formats::MakeDirs(dir);
  const formats::DracoSummary ms = WriteLayer(map, dir + "viewer_map.drc", origin, o);
  nlohmann::json meta = LoadStationsAndTrajectory(w);
  meta["session"] = session_id;
  meta["generated_at"] = NowIsoUtc();
  meta["software"] = SoftwareVersion();
  meta["origin"] = Vec(origin);
  meta["map"] = LayerJson(map, ms);
  meta["tls_max_distance_m"] = map.tls_max_distance_m;
  std::string coarse_b64;
  if (!coarse.xyz.empty()) {
    const formats::DracoSummary cs = WriteLayer(coarse, dir + "viewer_coarse.drc", origin, o);
    meta["coarse"] = LayerJson(coarse, cs);
    coarse_b64 = Base64(formats::ReadFile(dir + "viewer_coarse.drc"));
  } else {
    meta["coarse"] = nullptr;
  }
  if (!map.crs_code.empty()) {
    nlohmann::json c = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 10; ++k) c.push_back(map.crs.coeffs(r, k));
    }
    meta["crs"] = {{"code", map.crs_code},
                   {"centre", Vec(map.crs.centre)},
                   {"scale_m", map.crs.scale_m},
                   {"offset", Vec(map.crs.offset)},
                   {"coeffs", c},
                   {"fit_max_error_m", map.crs.max_error_m},
                   {"height", "WGS 84 ellipsoidal"}};
  } else {
    meta["crs"] = nullptr;
  }
  meta["notes"] = notes;

  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  h += "<title>hybridmap 3D view — " + HtmlEscape(session_id) + "</title><style>" +
       ViewerAsset("viewer.css") + "</style></head><body>\n";
  h += "<noscript>The 3D view needs JavaScript.</noscript>\n";
  h += Block("hm-meta", "application/json", ScriptJson(meta));
  h += Block("hm-map", "application/octet-stream",
             Base64(formats::ReadFile(dir + "viewer_map.drc")));
  h += Block("hm-coarse", "application/octet-stream", coarse_b64);
  h += Block("hm-draco-wasm", "application/octet-stream",
             Base64(ViewerAsset("vendor/draco_decoder.wasm")));
  h += "<script>" + ViewerAsset("vendor/three.bundle.min.js") + "</script>\n";
  h += "<script>" + ViewerAsset("vendor/draco_decoder.js") + "</script>\n";
  h += "<script>" + ViewerAsset("viewer.js") + "</script>\n</body></html>\n";
  formats::WriteFileAtomic(dir + "viewer.html", h);
  if (log) log->info("viewer: {} ({} bytes), {:.1f} s", dir + "viewer.html", h.size(), since());

  info["written"] = true;
  info["path"] = "viewer.html";
  info["bytes"] = h.size();
  info["map"] = meta["map"];
  info["coarse"] = meta["coarse"];
  info["crs"] = map.crs_code.empty() ? "local map frame" : map.crs_code;
  info["notes"] = notes;
  return info;
}

}  // namespace hm::reports
