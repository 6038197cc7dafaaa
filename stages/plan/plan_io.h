// The plan adapter's files (with paths): its inputs from W/ingest/ and W/coarse/, and the
// texts and clouds it writes to W/plan/.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "formats/point_cloud.h"
#include "stages/common/stage.h"
#include "stages/plan/plan.h"

namespace hm::plan {

// W/ingest/session.yaml (ROI unless opt overrides it, the gimbal's scan centre) and
// W/coarse/trajectory.tum + map.ply (field frame = row of the trajectory), each an input.
PlanInput ReadInputs(const PlanOptions& opt, RunContext& ctx);
// viewpoints.yaml: the viewpoints in driving order (what `simulate --stations` reads).
std::string ViewpointsYaml(const PlanResult& r);
// The ROI samples with their normals and how many planned scans cover each (opens in
// CloudCompare / MeshLab; what the coverage figures count).
formats::PointCloud SamplesCloud(const PlanResult& r);
// coverage.json (planning took `seconds`).
nlohmann::json CoverageJson(const PlanResult& r, double seconds);

}  // namespace hm::plan
