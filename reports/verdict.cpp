// The report's first screen: the verdict a survey lead reads in a minute — which checks fail,
// why (the figure, its threshold and what the stage's own figures say about the cause) and
// where to look (the section, the file, the 3D view's colour mode) — and the stages that
// failed or did not run.
#include "reports/verdict.h"

#include <cmath>
#include <filesystem>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "reports/html.h"

namespace hm::reports {
namespace fs = std::filesystem;

namespace {

double Num(const nlohmann::json& m, const std::string& st, const std::string& key, double dflt) {
  if (!m.contains(st) || !m[st].contains(key) || !m[st][key].is_number()) return dflt;
  return m[st][key].get<double>();
}

// The cell of the top-view error grid with the largest mean |d| ("x, y: d mm"), or "".
std::string WorstCell(const std::string& work) {
  const std::string p = work + "/metrics/error_grid_fine.csv";
  if (!fs::exists(p)) return "";
  const formats::CsvTable t = formats::ReadCsv(p);
  const int cx = t.Column("x_m"), cy = t.Column("y_m"), cv = t.Column("mean_abs_mm");
  if (cx < 0 || cy < 0 || cv < 0) return "";
  double best = -1, bx = 0, by = 0;
  for (const auto& r : t.rows) {
    double x = 0, y = 0, v = 0;
    if (!formats::ParseDouble(r[cx], &x) || !formats::ParseDouble(r[cy], &y) ||
        !formats::ParseDouble(r[cv], &v) || !(v > best)) {
      continue;
    }
    best = v, bx = x, by = y;
  }
  if (best < 0) return "";
  return "the worst cell of the top view is at x " + Fixed(bx, 1) + " m, y " + Fixed(by, 1) +
         " m (mean |d| " + Fixed(best, 1) + " mm)";
}

struct Advice {
  std::string why, where;
};

Advice Explain(const Check& c, const nlohmann::json& m, const std::string& work, bool have_viewer) {
  const std::string view = have_viewer ? "; the 3D view (viewer.html)" : "";
  Advice a;
  if (c.section == "calibration") {
    a.why = "LiDAR edges land " + c.value + " from the image edges after calibration";
    if (m.contains("calibrate") && m["calibrate"].contains("parameters_at_bounds") &&
        !m["calibrate"]["parameters_at_bounds"].empty()) {
      a.why +=
          "; parameters stopped on their bounds: " + m["calibrate"]["parameters_at_bounds"].dump();
    }
    if (m.contains("calibrate") && !m["calibrate"].value("converged", true)) {
      a.why += "; the solver did not converge";
    }
    a.where = "Calibration: the overlays before/after and the cost curves; " + work +
              "/calibrate/overlay_after.png. Colours of every deliverable depend on it";
  } else if (c.section == "coarse") {
    a.why = "the odometry's trajectory is " + c.value + " (RMSE) from the truth";
    a.where = "Coarse map: the top view of map and trajectory; " + work + "/coarse/frames.csv";
  } else if (c.section == "precision") {
    a.why = "the fine map's planes are " + c.value + " thick (median): the stations' scans do " +
            "not lie on each other, or the range noise is larger than usual";
    const double rej = Num(m, "fine", "edges_rejected", 0);
    if (rej > 0) a.why += "; fine rejected " + Fixed(rej, 0) + " scan pair(s)";
    a.where = "Precision: box plots and histograms; Fine map: the pair residual table (" + work +
              "/fine/edges.csv)";
  } else if (c.section == "accuracy") {
    a.why = "the fine map's surface is on average " + c.value + " from the TLS reference's";
    const std::string cell = WorstCell(work);
    if (!cell.empty()) a.why += "; " + cell;
    const double overlap = Num(m, "register", "overlap_percent", -1);
    if (overlap >= 0) a.why += "; registration overlap " + Fixed(overlap, 1) + " %";
    a.where = "Accuracy: the heat map and the distance table" + view +
              (have_viewer ? ", coloured by distance to TLS" : "");
  } else if (c.section == "deliverables") {
    a.why = "only " + c.value + " of the points took a colour: the rest were seen by no image";
    a.where = "Deliverables; " + work + "/export/deliverables.json (colorization)" + view +
              (have_viewer ? ", RGB: uncoloured points are grey" : "");
  }
  return a;
}

}  // namespace

std::string VerdictHtml(const std::vector<Check>& checks, const nlohmann::json& m,
                        const std::string& work, const std::vector<std::string>& stages,
                        const nlohmann::json& viewer) {
  const bool have_viewer = viewer.is_object() && viewer.value("written", false);
  std::vector<const Check*> failed, missing;
  for (const Check& c : checks) {
    if (c.verdict == "fail") failed.push_back(&c);
    if (c.verdict == "n/a") missing.push_back(&c);
  }
  std::vector<std::pair<std::string, std::string>> broken;  // stage, error
  std::vector<std::string> not_run;
  for (const std::string& st : stages) {
    if (m.contains(st)) continue;
    const std::string status = work + "/" + st + "/status.json";
    if (fs::exists(status)) {
      std::string err = "(unreadable status.json)";
      try {
        err = nlohmann::json::parse(formats::ReadFile(status)).value("error", "");
      } catch (const std::exception&) {
      }
      broken.emplace_back(st, err);
    } else {
      not_run.push_back(st);
    }
  }
  const bool fail = !failed.empty() || !broken.empty();
  const std::string cls = fail ? "fail" : (missing.empty() ? "pass" : "na");
  std::string h =
      "<div id=\"verdict\" class=\"verdict " + cls + "-box\"><p class=\"headline " + cls + "\">";
  if (fail) {
    h += "FAIL: " + std::to_string(failed.size()) + " of " + std::to_string(checks.size()) +
         " checks fail";
    if (!broken.empty()) h += ", " + std::to_string(broken.size()) + " stage(s) failed";
  } else if (!missing.empty()) {
    h += "INCOMPLETE: no check fails, " + std::to_string(missing.size()) + " of " +
         std::to_string(checks.size()) + " could not be evaluated";
  } else {
    h += "PASS: all " + std::to_string(checks.size()) + " checks pass";
  }
  h += "</p>\n";
  if (!failed.empty()) {
    h += "<table class=\"verdict-table\"><tr><th>failing check</th><th>why</th>"
         "<th>where to look</th></tr>\n";
    for (const Check* c : failed) {
      const Advice a = Explain(*c, m, work, have_viewer);
      h += "<tr><td class=\"fail\">" + HtmlEscape(c->name) + "<br>" + HtmlEscape(c->value) +
           " (limit " + HtmlEscape(c->threshold) + ")</td><td>" + HtmlEscape(a.why) +
           "</td><td><a href=\"#" + c->section + "\">" + HtmlEscape(a.where) + "</a></td></tr>\n";
    }
    h += "</table>\n";
  }
  for (const auto& [st, err] : broken) {
    h += "<p class=\"fail\">Stage " + HtmlEscape(st) + " failed: " + HtmlEscape(err) + " (" +
         HtmlEscape(work + "/" + st + "/log.txt") + ")</p>\n";
  }
  if (!missing.empty()) {
    std::string names;
    for (const Check* c : missing) names += (names.empty() ? "" : ", ") + c->name;
    h += "<p class=\"na\">Not evaluated (its stage did not run, or a simulated session's truth "
         "is needed): " +
         HtmlEscape(names) + ".</p>\n";
  }
  if (!not_run.empty()) {
    std::string names;
    for (const auto& s : not_run) names += (names.empty() ? "" : ", ") + s;
    h += "<p class=\"na\">Stages not run for this session: " + HtmlEscape(names) + ".</p>\n";
  }
  if (have_viewer) {
    h += "<p><a id=\"viewer-link\" href=\"viewer.html\">Open the 3D view</a> of the " +
         HtmlEscape(viewer.at("map").value("source", std::string("")) + " map (") +
         HtmlEscape(viewer.value("crs", std::string(""))) + ").</p>\n";
  } else if (viewer.is_object() && viewer.contains("reason")) {
    h += "<p class=\"na\">3D view not written: " +
         HtmlEscape(viewer.value("reason", std::string(""))) + ".</p>\n";
  }
  return h + "</div>\n";
}

}  // namespace hm::reports
