// The nightly summary: one row per session work dir (stage reached, pass/fail, error), written
// as OUT/status.json and a self-contained HTML page (OUT/index.html).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hm::reports {

struct SessionStatus {
  std::string name;  // the work dir's folder name (= the session folder's name)
  std::string work_dir;
  std::string stage_reached;  // last stage of the chain with a manifest ("" = none)
  std::vector<std::string> stages_done;
  bool passed = false;       // every expected stage done and the chain exited 0
  std::string failed_stage;  // first expected stage without a manifest
  std::string error;         // from W/<stage>/status.json, or the chain's exit
  int chain_exit_code = 0;   // from W/.chain.rc when present (written by pipeline/nightly.mk)
  std::string report_path;   // W/report/index.html when it exists (relative to OUT)
  std::string viewer_path;   // W/report/viewer.html (the 3D view) when it exists (relative)
};

// Reads one work dir; `stages` is the chain in order (expected to be complete).
SessionStatus ReadSessionStatus(const std::string& work_dir,
                                const std::vector<std::string>& stages);

nlohmann::json BatchStatusJson(const std::vector<SessionStatus>& sessions);
std::string BatchPageHtml(const std::vector<SessionStatus>& sessions, const std::string& title);

}  // namespace hm::reports
