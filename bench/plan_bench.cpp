// Plan benchmark: builds W/coarse/ from the truth (the TEST FIXTURE of
// tests/stage/plan_fixture.h, so the figures measure the planner, not coarse's odometry), runs
// the plan stage on it and prints coverage, viewpoints, the uniform-grid baseline and times.
//   build/bench/plan_bench W [frame_step] [--set plan.key=value]...
// W must hold W/ingest/ of a simulated session (hybridmap ingest --session S --work W).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/atomic_file.h"
#include "stages/plan/plan.h"
#include "tests/stage/plan_fixture.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: plan_bench W [frame_step] [--set plan.key=value]...\n");
    return 2;
  }
  hm::StageInvocation inv;
  inv.work_dir = argv[1];
  int frame_step = 2;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
      inv.sets.push_back(argv[++i]);
    } else {
      frame_step = std::atoi(argv[i]);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = hm::test::WriteCoarseFromTruth(inv.work_dir, {frame_step, 0.05});
  const double fixture_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fixture: %zu map points (every %d-th frame, 5 cm voxels) in %.1f s\n", n, frame_step,
              fixture_s);
  const int rc = hm::RunStageImpl(hm::plan::PlanStage(), inv);
  if (rc != 0) return rc;
  const auto cov =
      nlohmann::json::parse(hm::formats::ReadFile(inv.work_dir + "/plan/coverage.json"));
  const auto man =
      nlohmann::json::parse(hm::formats::ReadFile(inv.work_dir + "/plan/manifest.json"));
  std::printf("samples %d, coverable %.4f, plan: %d viewpoints -> coverage %.4f, route %.1f m\n",
              cov["samples"].get<int>(), cov["coverable_share"].get<double>(),
              cov["viewpoints"].get<int>(), cov["coverage"].get<double>(),
              cov["route_m"].get<double>());
  std::printf("uniform grid: %d viewpoints (spacing %.2f m) -> coverage %.4f\n",
              cov["grid_baseline"]["viewpoints"].get<int>(),
              cov["grid_baseline"]["spacing_m"].get<double>(),
              cov["grid_baseline"]["coverage"].get<double>());
  std::printf("planning %.2f s, stage wall %.2f s, peak RSS %.0f MiB\n",
              cov["planning_s"].get<double>(), man["wall_time_s"].get<double>(),
              man["peak_rss_mb"].get<double>());
  return 0;
}
