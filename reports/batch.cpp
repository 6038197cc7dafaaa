#include "reports/batch.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/manifest.h"
#include "reports/html.h"
#include "stages/common/stage.h"

namespace hm::reports {
namespace fs = std::filesystem;

namespace {

// The wall time and peak RSS of the session's stages, from their manifests.
void ReadStageFigures(const SessionStatus& s, double* wall_s, double* peak_rss_mb) {
  *wall_s = -1;
  *peak_rss_mb = -1;
  for (const std::string& st : s.stages_done) {
    try {
      const formats::Manifest m = formats::ReadManifest(s.work_dir + "/" + st + "/manifest.json");
      *wall_s = std::max(*wall_s, 0.0) + m.wall_time_s;
      *peak_rss_mb = std::max(*peak_rss_mb, m.peak_rss_mb);
    } catch (const std::exception&) {
      // An unreadable manifest shows in the session's own report; here it adds no figures.
    }
  }
}

// W/.job.json (pipeline/slurm/summary.sh): the scheduler's view of the session's job. Figures
// it lacks come from the manifests.
void ReadJob(SessionStatus* s) {
  double wall = -1, rss = -1;
  ReadStageFigures(*s, &wall, &rss);
  s->wall_s = wall;
  s->peak_rss_mb = rss;
  s->rss_source = rss >= 0 ? "manifests" : "";
  const std::string path = s->work_dir + "/.job.json";
  if (!fs::exists(path)) return;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(formats::ReadFile(path));
  } catch (const std::exception& e) {
    s->job_state = "unreadable " + path + ": " + e.what();
    return;
  }
  auto text = [&j](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  s->job_id = text("job_id");
  s->job_state = text("state");
  s->node = text("node");
  s->job_source = text("source");
  if (j.contains("wall_s") && j["wall_s"].is_number()) s->wall_s = j["wall_s"].get<double>();
  // The scheduler samples the job's memory (every few seconds) and can miss a short peak that
  // a stage measured exactly (getrusage): the larger of the two is the job's peak.
  if (j.contains("peak_rss_mb") && j["peak_rss_mb"].is_number() &&
      j["peak_rss_mb"].get<double>() >= s->peak_rss_mb) {
    s->peak_rss_mb = j["peak_rss_mb"].get<double>();
    s->rss_source = text("rss_source");
  }
}

// A figure, or null when unknown (< 0).
nlohmann::json OrNull(double v) { return v < 0 ? nlohmann::json() : nlohmann::json(v); }

std::string WallText(double s) {
  if (s < 0) return "-";
  char buf[48];
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%.1f s", s);
  } else {
    std::snprintf(buf, sizeof(buf), "%d min %02d s", int(s) / 60, int(s) % 60);
  }
  return buf;
}

std::string RssText(const SessionStatus& s) {
  if (s.peak_rss_mb < 0) return "-";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.0f MiB", s.peak_rss_mb);
  return std::string(buf) + " (" + s.rss_source + ")";
}

}  // namespace

SessionStatus ReadSessionStatus(const std::string& work_dir,
                                const std::vector<std::string>& stages) {
  SessionStatus s;
  s.work_dir = work_dir;
  s.name = fs::path(work_dir).filename().string();
  if (s.name.empty()) s.name = fs::path(work_dir).parent_path().filename().string();
  for (const std::string& st : stages) {
    const std::string dir = work_dir + "/" + st;
    if (fs::exists(dir + "/manifest.json")) {
      s.stages_done.push_back(st);
      s.stage_reached = st;
      continue;
    }
    if (s.failed_stage.empty()) {
      s.failed_stage = st;
      const std::string status = dir + "/status.json";
      if (fs::exists(status)) {
        try {
          s.error = nlohmann::json::parse(formats::ReadFile(status)).value("error", "");
        } catch (const std::exception& e) {
          s.error = std::string("unreadable status.json: ") + e.what();
        }
      }
    }
  }
  const std::string rc_path = work_dir + "/.chain.rc";
  if (fs::exists(rc_path)) {
    try {
      s.chain_exit_code = std::stoi(formats::ReadFile(rc_path));
    } catch (const std::exception&) {
      s.chain_exit_code = -1;
    }
  }
  s.passed = s.failed_stage.empty() && s.chain_exit_code == 0;
  if (!s.passed && s.error.empty()) {
    s.error = s.failed_stage.empty()
                  ? "chain exited with code " + std::to_string(s.chain_exit_code)
                  : "stage '" + s.failed_stage + "' did not run (see " + work_dir + "/.chain.log)";
  }
  if (fs::exists(work_dir + "/report/index.html")) s.report_path = s.name + "/report/index.html";
  ReadJob(&s);
  if (fs::exists(work_dir + "/report/viewer.html")) s.viewer_path = s.name + "/report/viewer.html";
  return s;
}

nlohmann::json BatchStatusJson(const std::vector<SessionStatus>& sessions) {
  nlohmann::json j;
  j["generated_at"] = NowIsoUtc();
  j["software_version"] = SoftwareVersion();
  int failed = 0;
  j["sessions"] = nlohmann::json::array();
  for (const auto& s : sessions) {
    failed += s.passed ? 0 : 1;
    j["sessions"].push_back({{"session", s.name},
                             {"work_dir", s.work_dir},
                             {"stage_reached", s.stage_reached},
                             {"stages_done", s.stages_done},
                             {"status", s.passed ? "pass" : "fail"},
                             {"failed_stage", s.failed_stage},
                             {"error", s.error},
                             {"job_id", s.job_id},
                             {"job_state", s.job_state},
                             {"node", s.node},
                             {"job_source", s.job_source},
                             {"wall_s", OrNull(s.wall_s)},
                             {"peak_rss_mb", OrNull(s.peak_rss_mb)},
                             {"rss_source", s.rss_source}});
  }
  j["total"] = sessions.size();
  j["failed"] = failed;
  return j;
}

std::string BatchPageHtml(const std::vector<SessionStatus>& sessions, const std::string& title) {
  std::ostringstream h;
  int failed = 0;
  for (const auto& s : sessions) failed += s.passed ? 0 : 1;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>" << HtmlEscape(title) << "</title><style>"
    << "body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse}"
    << "td,th{border:1px solid #ccc;padding:4px 10px;text-align:left}"
    << ".pass{color:#0a0;font-weight:bold}.fail{color:#c00;font-weight:bold}"
    << "</style></head><body>\n<h1>" << HtmlEscape(title) << "</h1>\n<p>" << sessions.size()
    << " session(s), " << failed << " failed. Generated " << HtmlEscape(NowIsoUtc()) << " by "
    << HtmlEscape(SoftwareVersion()) << ".</p>\n"
    << "<table><tr><th>session</th><th>result</th><th>stage reached</th><th>error</th>"
    << "<th>job</th><th>state</th><th>node</th><th>wall time</th><th>peak RSS</th>"
    << "<th>report</th></tr>\n";
  for (const auto& s : sessions) {
    h << "<tr><td>" << HtmlEscape(s.name) << "</td><td class=\"" << (s.passed ? "pass" : "fail")
      << "\">" << (s.passed ? "pass" : "fail") << "</td><td>"
      << HtmlEscape(s.stage_reached.empty() ? "(none)" : s.stage_reached) << "</td><td>"
      << HtmlEscape(s.error) << "</td><td>" << HtmlEscape(s.job_id.empty() ? "-" : s.job_id)
      << "</td><td>" << HtmlEscape(s.job_state.empty() ? "-" : s.job_state) << "</td><td>"
      << HtmlEscape(s.node.empty() ? "-" : s.node) << "</td><td>" << WallText(s.wall_s)
      << "</td><td>" << HtmlEscape(RssText(s)) << "</td><td>";
    if (!s.report_path.empty()) {
      h << "<a href=\"" << HtmlEscape(s.report_path) << "\">report</a>";
      if (!s.viewer_path.empty()) {
        h << " · <a class=\"viewer\" href=\"" << HtmlEscape(s.viewer_path) << "\">3D view</a>";
      }
    } else {
      h << "-";
    }
    h << "</td></tr>\n";
  }
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace hm::reports
