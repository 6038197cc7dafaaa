// report: the self-contained HTML QA report of one session, W/report/index.html (issue 10).
// Sections appear for the stages that ran; a check whose stage did not run is shown as
// "not available", never as passed.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace spdlog {
class logger;
}

#include "reports/viewer.h"
#include "stages/common/stage.h"

namespace hm::reports {

struct ReportOptions : StageOptions {
  double max_projection_error_px;  // calibration check threshold [px]
  double max_ate_m;                // coarse trajectory ATE threshold, when truth exists [m]
  double max_fine_precision_mm;    // fine-map plane thickness (median 4√λ3) threshold [mm]
  double max_accuracy_mm;          // fine-map surface offset (mean |d|) vs TLS threshold [mm]
  double min_colour_coverage;      // share of exported points with a colour [0..1]
  int thumbnail_px;                // longest side of inlined raster pictures [px]
  ViewerOptions viewer;            // the 3D view, report.viewer_* keys

  void Bind(OptionBinder& b) override;
};

// The stages of the chain in order (the folders the report looks for under W).
const std::vector<std::string>& ChainStages();

struct Check {
  std::string name;
  std::string section;    // id of the report section to look at
  std::string value;      // measured, formatted with unit; "" when not available
  std::string threshold;  // formatted with unit
  std::string verdict;    // "pass", "fail" or "n/a"
};

// Evaluates the checks from the manifests' metrics (keyed by stage name).
std::vector<Check> EvaluateChecks(const ReportOptions& o, const nlohmann::json& metrics_by_stage);

// Renders the whole page; `work_dir` is where figures are read from. `viewer` is what
// WriteViewer returned (the page links the 3D view when it was written), or null.
// A section that cannot be drawn is replaced by its error (and logged to `log` when given).
std::string RenderReport(const ReportOptions& o, const std::string& work_dir,
                         spdlog::logger* log = nullptr, const nlohmann::json& viewer = nullptr);

const StageDef& ReportStage();

}  // namespace hm::reports
