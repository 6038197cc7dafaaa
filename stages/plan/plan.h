// plan: stationary viewpoints for the region of interest, from the coarse map (issue 7).
// Reads W/coarse/map.ply + trajectory.tum and W/ingest/session.yaml (ROI, gimbal); writes
// W/plan/viewpoints.yaml (what `hybridmap simulate --stations` reads), coverage.json and
// plan.svg. See docs/plan.md.
#pragma once

#include <string>
#include <vector>

#include "stages/common/stage.h"
#include "stages/plan/planner.h"

namespace hm::plan {

// Every key binds straight into the planner's options (planner.h and the structs it holds);
// the ROI overrides are the adapter's (empty: session.yaml's roi).
struct PlanOptions : StageOptions {
  PlannerOptions planner;           // occupancy, floor, surface, scanner, selection, candidates
  std::vector<double> roi_polygon;  // x0, y0, x1, y1, ... map frame; empty = session.yaml [m]
  std::vector<double> roi_z;        // [z_min, z_max]; empty = session.yaml [m]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

// The top-view SVG: coarse map density, reachable floor, ROI outline, samples coloured by how
// many planned scans cover them, the route and the numbered viewpoints.
std::string PlanSvg(const PlanInput& in, const PlanResult& r);

const StageDef& PlanStage();

}  // namespace hm::plan
