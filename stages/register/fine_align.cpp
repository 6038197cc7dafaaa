// Fine alignment: the project's GICP (stages/common/gicp.h) over shrinking pair distances.
#include "stages/common/gicp.h"
#include "stages/register/register.h"

namespace hm::reg {

FineResult FineAlign(const Points& target, const Points& source,
                     const Eigen::Isometry3d& initial_target_from_source,
                     const RegisterOptions& o) {
  GicpOptions g = o.gicp;
  const Eigen::Matrix3d grid = o.oblique_grid ? ObliqueGrid() : Eigen::Matrix3d::Identity();
  const GicpCloud tc(Downsample(target, o.voxel_size_m, grid), g);
  const GicpCloud sc(Downsample(source, o.voxel_size_m, grid), g);
  FineResult res;
  Eigen::Isometry3d T = initial_target_from_source;
  for (double dist : o.gicp_max_correspondence_m) {
    g.max_correspondence_distance_m = dist;
    const GicpResult r = AlignGicp(tc, sc, T, g);
    FineRun run;
    run.max_correspondence_m = dist;
    run.converged = r.converged;
    run.iterations = r.iterations;
    run.inliers = r.num_inliers;
    run.fitness = r.fitness;
    run.message = r.message;
    res.runs.push_back(run);
    // A run that hit its iteration limit still moved closer; the last one must converge.
    T = r.target_from_source;
  }
  res.converged = !res.runs.empty() && res.runs.back().converged;
  res.target_from_source = T;
  return res;
}

}  // namespace hm::reg
