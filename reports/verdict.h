// The verdict on the report's first screen (issue 25): PASS / FAIL / INCOMPLETE, each failing
// check with why and where to look, stages that failed (their status.json error) or did not
// run, and the link to the 3D view.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reports/report.h"

namespace hm::reports {

// `metrics` is keyed by stage (the manifests that exist), `stages` the chain's stages in
// order, `viewer` what WriteViewer returned (or null). Returns <div id="verdict">.
std::string VerdictHtml(const std::vector<Check>& checks, const nlohmann::json& metrics,
                        const std::string& work_dir, const std::vector<std::string>& stages,
                        const nlohmann::json& viewer);

}  // namespace hm::reports
