// The nightly summary: one row per session work dir (stage reached, pass/fail, error; the job
// that ran it: id, state, node, wall time, peak RSS), written as OUT/status.json and a
// self-contained HTML page (OUT/index.html).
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
  // The session's job when a scheduler ran it (W/.job.json, pipeline/slurm/summary.sh).
  std::string job_id;      // "<array job id>_<task id>" ("" = not run by a scheduler)
  std::string job_state;   // the scheduler's state: COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
  std::string node;        // where it ran
  std::string job_source;  // where the job's figures come from: sacct, scontrol or the job
  // The job's elapsed time, else the sum of the stages' wall times from their manifests [s];
  // < 0 when neither is known.
  double wall_s = -1;
  // The larger of the job's MaxRSS (sacct, or sstat at the job's end; sampled) and the largest
  // peak RSS among the stages' manifests (exact, per process) [MiB]; < 0 when neither is known.
  double peak_rss_mb = -1;
  std::string rss_source;   // sacct, sstat or manifests
  std::string viewer_path;  // W/report/viewer.html (the 3D view) when it exists (relative)
};

// Reads one work dir; `stages` is the chain in order (expected to be complete).
SessionStatus ReadSessionStatus(const std::string& work_dir,
                                const std::vector<std::string>& stages);

nlohmann::json BatchStatusJson(const std::vector<SessionStatus>& sessions);
std::string BatchPageHtml(const std::vector<SessionStatus>& sessions, const std::string& title);

}  // namespace hm::reports
