#include "reports/report.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/manifest.h"
#include "formats/session.h"
#include "formats/yaml_util.h"
#include "reports/html.h"
#include "reports/sections.h"
#include "reports/verdict.h"
#include "reports/viewer.h"

namespace hm::reports {
namespace fs = std::filesystem;

void ReportOptions::Bind(OptionBinder& b) {
  b.Double("max_projection_error_px", &max_projection_error_px, "px",
           "Calibration passes when the projection error (eq. 10) is at most this", 0, 100);
  b.Double("max_ate_m", &max_ate_m, "m", "Coarse passes when the ATE vs truth is at most this", 0,
           10);
  b.Double("max_fine_precision_mm", &max_fine_precision_mm, "mm",
           "Fine map passes when the median plane thickness 4*sqrt(l3) is at most this", 0, 1000);
  b.Double("max_accuracy_mm", &max_accuracy_mm, "mm",
           "Fine map passes when its surface is on average at most this far from the TLS "
           "reference's (mean |offset| of local planes)",
           0, 1000);
  b.Double("min_colour_coverage", &min_colour_coverage, "",
           "Export passes when at least this share of points has a colour", 0, 1);
  b.Int("thumbnail_px", &thumbnail_px, "px",
        "Longest side of the JPEG thumbnails of inlined raster pictures", 64, 8192);
  b.Bool("viewer", &viewer.enabled, "Write the 3D view W/report/viewer.html");
  b.Int("viewer_max_points", &viewer.max_points, "count",
        "Points of the map in the 3D view, at most (one per voxel: even density)", 1000, 50000000);
  b.Int("viewer_coarse_max_points", &viewer.coarse_max_points, "count",
        "Points of the coarse map in the 3D view, at most", 1000, 50000000);
  b.Double("viewer_voxel_m", &viewer.voxel_m, "m",
           "Smallest voxel of the 3D view's subset (grown until the budget holds)", 0.001, 10);
  b.Double("viewer_max_error_m", &viewer.max_error_m, "m",
           "Draco position error bound of the 3D view's maps", 1e-5, 0.1);
}

const std::vector<std::string>& ChainStages() {
  static const std::vector<std::string> k = {"ingest", "calibrate", "coarse",  "plan",
                                             "fine",   "register",  "metrics", "export"};
  return k;
}

namespace {

// metrics[stage][key] as a number, when present.
bool Metric(const nlohmann::json& m, const std::string& stage, const std::string& key, double* v) {
  if (!m.contains(stage) || !m[stage].contains(key) || !m[stage][key].is_number()) return false;
  *v = m[stage][key].get<double>();
  return true;
}

Check MakeCheck(const std::string& name, const std::string& section, bool have, double value,
                double threshold, bool lower_is_better, const std::string& unit, int decimals) {
  Check c;
  c.name = name;
  c.section = section;
  c.threshold = (lower_is_better ? "<= " : ">= ") + Fixed(threshold, decimals) + " " + unit;
  if (!have) {
    c.verdict = "n/a";
    return c;
  }
  c.value = Fixed(value, decimals) + " " + unit;
  const bool ok = lower_is_better ? value <= threshold : value >= threshold;
  c.verdict = ok ? "pass" : "fail";
  return c;
}

formats::SessionMeta SessionMetaOf(const std::string& work_dir) {
  formats::SessionMeta meta;
  const std::string syaml = work_dir + "/ingest/session.yaml";
  if (fs::exists(syaml)) {
    formats::Diagnostics d;
    meta = formats::SessionMetaFromYaml(formats::LoadYamlFile(syaml), syaml, &d);
  }
  return meta;
}

}  // namespace

std::vector<Check> EvaluateChecks(const ReportOptions& o, const nlohmann::json& m) {
  double v = 0;
  std::vector<Check> out;
  bool have = Metric(m, "calibrate", "projection_error_px", &v);
  out.push_back(MakeCheck("Projection error (eq. 10)", "calibration", have, v,
                          o.max_projection_error_px, true, "px", 2));
  have = Metric(m, "coarse", "ate_m", &v);
  out.push_back(MakeCheck("Coarse ATE vs truth", "coarse", have, v, o.max_ate_m, true, "m", 3));
  have = Metric(m, "metrics", "fine_precision_median_mm", &v);
  out.push_back(MakeCheck("Fine precision (median 4√λ3)", "precision", have, v,
                          o.max_fine_precision_mm, true, "mm", 1));
  // The surface figure (plane offsets, docs/metrics.md): per-point distances include the range
  // noise (mean |d| ≈ 0.8σ) and say nothing of where the map puts the surface.
  have = Metric(m, "metrics", "fine_surface_accuracy_mean_abs_mm", &v);
  out.push_back(MakeCheck("Fine accuracy vs TLS (surface offset, mean |d|)", "accuracy", have, v,
                          o.max_accuracy_mm, true, "mm", 1));
  have = Metric(m, "export", "colour_coverage", &v);
  out.push_back(
      MakeCheck("Colour coverage", "deliverables", have, v, o.min_colour_coverage, false, "", 3));
  return out;
}

std::string RenderReport(const ReportOptions& o, const std::string& work_dir, spdlog::logger* log,
                         const nlohmann::json& viewer) {
  nlohmann::json metrics = nlohmann::json::object();
  std::vector<std::vector<std::string>> run_rows;
  std::vector<std::pair<std::string, double>> times;
  std::vector<formats::Manifest> manifests;
  for (const std::string& st : ChainStages()) {
    const std::string p = work_dir + "/" + st + "/manifest.json";
    if (!fs::exists(p)) continue;
    formats::Manifest man = formats::ReadManifest(p);
    metrics[st] = man.metrics;
    run_rows.push_back({st, Fixed(man.wall_time_s, 2), Fixed(man.peak_rss_mb, 0),
                        man.software_version, man.config_hash.substr(0, 12), man.finished_at});
    times.emplace_back(st, man.wall_time_s);
    manifests.push_back(man);
  }
  const formats::SessionMeta meta = SessionMetaOf(work_dir);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>hybridmap QA report — " << HtmlEscape(meta.session_id) << "</title><style>"
    << "body{font-family:sans-serif;margin:2em;max-width:1100px;color:#222}"
    << "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
    << "text-align:left}.pass{color:#0a0;font-weight:bold}.fail{color:#c00;font-weight:bold}"
    << ".na{color:#888}.fig{max-width:100%}section{margin-bottom:2em}"
    << ".verdict{border:2px solid #888;padding:0.2em 1em;margin:1em 0}.fail-box{border-color:#c00}"
    << ".pass-box{border-color:#0a0}.headline{font-size:1.3em}</style></head><body>\n";
  h << "<h1>QA report: " << HtmlEscape(meta.session_id) << "</h1>\n";
  const std::vector<Check> checks = EvaluateChecks(o, metrics);
  h << VerdictHtml(checks, metrics, work_dir, ChainStages(), viewer);
  h << "<section id=\"summary\"><h2>Summary</h2><p>Site: " << HtmlEscape(meta.site)
    << " · recorded " << HtmlEscape(meta.recorded_at) << " · " << manifests.size()
    << " stage(s) ran</p>\n<table><tr><th>check</th><th>value</th><th>threshold</th>"
    << "<th>result</th></tr>\n";
  for (const Check& c : checks) {
    const std::string cls = c.verdict == "n/a" ? "na" : c.verdict;
    h << "<tr><td>" << HtmlEscape(c.name) << "</td><td>"
      << HtmlEscape(c.value.empty() ? "not available" : c.value) << "</td><td>"
      << HtmlEscape(c.threshold) << "</td><td class=\"" << cls << "\">" << HtmlEscape(c.verdict)
      << "</td></tr>\n";
  }
  h << "</table>\n";
  if (metrics.contains("ingest"))
    h << "<p>Session input (ingest):</p>" << MetricsDetails(metrics["ingest"]);
  h << "</section>\n";
  const SectionInput in{work_dir, metrics, o.thumbnail_px};
  // A section whose files cannot be read says so in its place; the rest of the page stands.
  const std::vector<std::pair<const char*, std::string (*)(const SectionInput&)>> sections = {
      {"calibration", CalibrationSection},
      {"coarse", CoarseSection},
      {"plan", PlanSection},
      {"fine", FineSection},
      {"precision", PrecisionSection},
      {"accuracy", AccuracySection},
      {"deliverables", DeliverablesSection}};
  for (const auto& [id, section] : sections) {
    try {
      h << section(in);
    } catch (const std::exception& e) {
      if (log) log->warn("report: section {}: {}", id, e.what());
      h << SectionStart(id, id)
        << "<p class=\"fail\">This section could not be drawn: " << HtmlEscape(e.what())
        << "</p></section>\n";
    }
  }
  h << "<section id=\"run\"><h2>Run</h2>\n"
    << Table({"stage", "wall time (s)", "peak RSS (MiB)", "software", "config hash", "finished"},
             run_rows)
    << SvgBars(times, "s") << "</section>\n</body></html>\n";
  return h.str();
}

namespace {
void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const ReportOptions&>(base);
  if (!fs::exists(ctx.WorkPath("ingest/manifest.json"))) {
    throw DataError("report: " + ctx.WorkPath("ingest/manifest.json") +
                    " is missing (run ingest first)");
  }
  for (const std::string& st : ChainStages()) {
    const std::string p = ctx.WorkPath(st + "/manifest.json");
    if (fs::exists(p)) ctx.AddInput(p);
  }
  // The 3D view first: the index page links it (or says why there is none).
  nlohmann::json viewer;
  try {
    viewer =
        WriteViewer(o.viewer, ctx.work_dir(), SessionMetaOf(ctx.work_dir()).session_id, &ctx.log());
  } catch (const std::exception& e) {
    ctx.log().warn("report: 3D view: {}", e.what());
    viewer = {{"written", false}, {"reason", std::string("could not be drawn: ") + e.what()}};
  }
  ctx.metrics()["viewer_written"] = viewer.value("written", false);
  if (viewer.value("written", false)) {
    ctx.metrics()["viewer_points"] = viewer["map"]["points"];
    ctx.metrics()["viewer_bytes"] = viewer["bytes"];
    for (const char* f : {"viewer.html", "viewer_map.drc", "viewer_coarse.drc"}) {
      if (fs::exists(ctx.StagePath(f))) ctx.AddOutput(ctx.StagePath(f));
    }
  }
  const std::string out = ctx.StagePath("index.html");
  formats::WriteFileAtomic(out, RenderReport(o, ctx.work_dir(), &ctx.log(), viewer));
  ctx.AddOutput(out);
  ctx.log().info("report: {}", fs::absolute(out).string());
}
}  // namespace

const StageDef& ReportStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "report";
    d.info.summary = "Write the self-contained HTML QA report of a session";
    d.info.doc =
        "Reads every stage's manifest under W and writes W/report/index.html: a pass/fail summary "
        "against the thresholds below, one section per stage (figures inlined, metrics), and the "
        "run table (stage times, peak memory, software version, config hash). With --batch "
        "DIR... --out OUT it writes the nightly summary instead (OUT/index.html, OUT/status.json).";
    d.make_options = [] { return std::make_unique<ReportOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::reports
