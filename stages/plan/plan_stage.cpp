// The plan stage adapter: reads the coarse map and the session (plan_io.h), plans, writes
// W/plan/.
#include <chrono>
#include <nlohmann/json.hpp>

#include "formats/atomic_file.h"
#include "formats/ply.h"
#include "stages/plan/plan.h"
#include "stages/plan/plan_io.h"

namespace hm::plan {
namespace {

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& opt = static_cast<const PlanOptions&>(base);
  const PlanInput in = ReadInputs(opt, ctx);
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  try {
    r = Plan(in, opt.planner, [&](const std::string& m) { ctx.log().info("{}", m); });
  } catch (const std::invalid_argument& e) {
    throw DataError(e.what());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.selection.converged) {
    ctx.log().warn("target coverage {:.1f} % not reached: {:.1f} % with {} viewpoints",
                   100 * opt.planner.selection.target_coverage, 100 * r.coverage,
                   r.viewpoints.size());
  }
  const nlohmann::json cov = CoverageJson(r, seconds);
  formats::WriteFileAtomic(ctx.StagePath("viewpoints.yaml"), ViewpointsYaml(r));
  formats::WriteFileAtomic(ctx.StagePath("coverage.json"), cov.dump(2) + "\n");
  formats::WriteFileAtomic(ctx.StagePath("plan.svg"), PlanSvg(in, r));
  formats::WritePly(ctx.StagePath("samples.ply"), SamplesCloud(r));
  for (const char* f : {"viewpoints.yaml", "coverage.json", "plan.svg", "samples.ply"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
  for (const char* k : {"samples", "coverable_share", "coverage", "viewpoints", "target_reached",
                        "candidates", "route_m", "grid_baseline", "planning_s"}) {
    ctx.metrics()[k] = cov[k];
  }
  ctx.log().info("{} viewpoints, {:.1f} % of {} ROI samples covered (uniform grid: {}), {:.1f} s",
                 r.viewpoints.size(), 100 * r.coverage, r.samples.size(),
                 r.grid_baseline.chosen.size(), seconds);
}

}  // namespace

const StageDef& PlanStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "plan";
    d.info.summary = "Plan stationary viewpoints that cover the region of interest";
    d.info.doc =
        "Reads W/coarse/map.ply (field frame = row of trajectory.tum), W/coarse/trajectory.tum "
        "and W/ingest/session.yaml (ROI, gimbal). Builds an occupancy grid (free space along "
        "the mobile run's rays), the floor reachable from the trajectory and surface samples "
        "of the ROI; scores candidate viewpoints by ray casting (range, blind cone, incidence, "
        "point spacing, occlusion), picks them by lazy greedy set cover with an overlap "
        "constraint plus local improvement, orders them by nearest neighbour + 2-opt on floor "
        "paths. Writes W/plan/viewpoints.yaml (for `simulate --stations`), coverage.json, "
        "plan.svg and manifest.json. See docs/plan.md.";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<PlanOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::plan
