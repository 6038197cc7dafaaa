#include "reports/batch.h"

#include <filesystem>
#include <sstream>

#include "formats/atomic_file.h"
#include "reports/html.h"
#include "stages/common/stage.h"

namespace hm::reports {
namespace fs = std::filesystem;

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
                             {"error", s.error}});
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
    << "<th>report</th></tr>\n";
  for (const auto& s : sessions) {
    h << "<tr><td>" << HtmlEscape(s.name) << "</td><td class=\"" << (s.passed ? "pass" : "fail")
      << "\">" << (s.passed ? "pass" : "fail") << "</td><td>"
      << HtmlEscape(s.stage_reached.empty() ? "(none)" : s.stage_reached) << "</td><td>"
      << HtmlEscape(s.error) << "</td><td>";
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
