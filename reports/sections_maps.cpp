// Precision, accuracy and deliverables sections of the QA report (the paper's Fig. 11b, 11c).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "reports/html.h"
#include "reports/plots.h"
#include "reports/sections.h"

namespace hm::reports {
namespace fs = std::filesystem;
namespace {

double Cell(const formats::CsvTable& t, size_t row, int col) {
  double v = std::nan("");
  if (col >= 0) formats::ParseDouble(t.rows[row][col], &v);
  return v;
}
std::vector<double> Column(const formats::CsvTable& t, const std::string& name) {
  std::vector<double> out;
  const int c = t.Column(name);
  if (c < 0) return out;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double v = Cell(t, i, c);
    if (std::isfinite(v)) out.push_back(v);
  }
  return out;
}

}  // namespace

std::string PrecisionSection(const SectionInput& in) {
  std::string h = SectionStart("precision", "Precision (plane thickness 4√λ3)");
  const std::string planes = in.work + "/metrics/planes.csv";
  if (!in.metrics.contains("metrics") || !fs::exists(planes)) return h + NotRun("metrics");
  const formats::CsvTable t = formats::ReadCsv(planes);
  std::vector<BoxSample> boxes;
  std::vector<HistSeries> hist;
  std::vector<std::vector<std::string>> rows;
  double hi = 0;
  for (const char* map : {"coarse", "fine"}) {
    BoxSample b{map, Column(t, std::string(map) + "_thickness_mm")};
    if (b.values.empty()) continue;
    hi = std::max(hi, Quantile(b.values, 0.98));
    rows.push_back({map, std::to_string(b.values.size()), Fixed(Quantile(b.values, 0.25), 1),
                    Fixed(Quantile(b.values, 0.5), 1), Fixed(Quantile(b.values, 0.75), 1),
                    Fixed(Quantile(b.values, 0.9), 1)});
    boxes.push_back(std::move(b));
  }
  if (boxes.empty()) return h + "<p class=\"na\">No common planes were measured.</p></section>\n";
  for (const auto& b : boxes) hist.push_back(MakeHistogram(b.name, b.values, 0, hi, 30));
  h += "<p>The same planes for every map (centres from the registered TLS when present).</p>" +
       Table({"map", "planes", "q1 [mm]", "median [mm]", "q3 [mm]", "90th pct [mm]"}, rows) +
       SvgBoxPlot(boxes, "thickness [mm]") + SvgHistogram(hist, "plane thickness 4√λ3 [mm]");
  return h + "</section>\n";
}

std::string AccuracySection(const SectionInput& in) {
  std::string h = SectionStart("accuracy", "Accuracy (registration to TLS, distances)");
  if (!in.metrics.contains("register") && !in.metrics.contains("metrics")) {
    return h + NotRun("register, metrics");
  }
  if (in.metrics.contains("register")) {
    const auto& r = in.metrics["register"];
    h += "<h3>Registration (tls_from_map)</h3>" +
         Table({"initial", "overlap [%]", "residual median [mm]", "RMSE [mm]", "vs truth [mm]",
                "vs truth [deg]"},
               {{r.value("initial_method", ""), Val(r, "overlap_percent", 1),
                 Val(r, "residual_median_mm", 1), Val(r, "residual_rmse_mm", 1),
                 Val(r, "truth_translation_error_mm", 2), Val(r, "truth_rotation_error_deg", 4)}});
  }
  const std::string d = in.work + "/metrics/";
  if (fs::exists(d + "accuracy.csv")) {
    const formats::CsvTable t = formats::ReadCsv(d + "accuracy.csv");
    h += "<h3>Distances (point-to-plane: mean of |d|)</h3>" + Table(t.header, t.rows);
  }
  std::vector<HistSeries> hist;
  for (const char* map : {"coarse", "fine"}) {
    const std::string p = d + "error_histogram_" + map + ".csv";
    if (!fs::exists(p)) continue;
    const formats::CsvTable t = formats::ReadCsv(p);
    hist.push_back({map, Column(t, "lo_mm"), Column(t, "hi_mm"), Column(t, "count")});
  }
  if (!hist.empty()) {
    h += "<h3>Point-to-plane distance to the TLS</h3>" + SvgHistogram(hist, "|d| [mm]");
  }
  for (const char* map : {"fine", "coarse"}) {  // the best map's heat map
    const std::string p = d + "error_grid_" + map + ".csv";
    if (!fs::exists(p)) continue;
    const formats::CsvTable t = formats::ReadCsv(p);
    std::vector<HeatCell> cells;
    std::vector<double> mags;
    for (size_t i = 0; i < t.rows.size(); ++i) {
      cells.push_back({Cell(t, i, t.Column("x_m")), Cell(t, i, t.Column("y_m")),
                       Cell(t, i, t.Column("cell_m")), Cell(t, i, t.Column("mean_abs_mm"))});
      mags.push_back(cells.back().value);
    }
    const double limit = std::max(1.0, std::ceil(Quantile(mags, 0.95)));
    h += "<h3>Top view: mean |point-to-plane distance| to the TLS per cell, " + std::string(map) +
         " map</h3>" + SvgHeatMap(cells, limit, "mm");
    break;
  }
  if (in.metrics.contains("metrics")) h += MetricsDetails(in.metrics["metrics"]);
  return h + "</section>\n";
}

std::string DeliverablesSection(const SectionInput& in) {
  std::string h = SectionStart("deliverables", "Deliverables");
  const std::string d = in.work + "/export/";
  if (!in.metrics.contains("export") || !fs::exists(d + "deliverables.json")) {
    return h + NotRun("export");
  }
  const auto j = nlohmann::json::parse(formats::ReadFile(d + "deliverables.json"));
  std::string crs = "local map frame";
  if (j.contains("crs") && j["crs"].is_object()) {
    const auto& c = j["crs"];
    if (c.contains("frame") && c["frame"].is_string()) crs = c["frame"].get<std::string>();
    if (c.contains("code") && c["code"].is_string()) crs += " · " + c["code"].get<std::string>();
  }
  if (crs.find("local") != std::string::npos) crs += " (no georeference)";
  h += Table(
      {"CRS", "points", "coloured", "colour coverage"},
      {{crs, Val(j, "points", 0), Val(j, "colored_points", 0), Val(j, "colour_coverage", 3)}});
  std::vector<std::vector<std::string>> rows;
  if (fs::exists(d + "SHA256SUMS")) {
    std::ifstream f(d + "SHA256SUMS");
    for (std::string line; std::getline(f, line);) {
      const auto sp = line.find(' ');
      if (sp == std::string::npos) continue;
      std::string name = line.substr(sp);
      name.erase(0, name.find_first_not_of(" *"));
      const std::string p = d + name;
      rows.push_back(
          {name, fs::exists(p) ? std::to_string(fs::file_size(p)) : "missing", line.substr(0, sp)});
    }
  }
  h += Table({"file", "bytes", "SHA-256"}, rows);
  return h + MetricsDetails(in.metrics["export"]) + "</section>\n";
}

}  // namespace hm::reports
