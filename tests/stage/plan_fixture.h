// TEST FIXTURE, not the coarse stage: builds W/coarse/{trajectory.tum, map.ply} the way the
// coarse stage lays them out (docs/coarse.md) from a simulated session's frames placed by the
// *true* trajectory, so that plan can be tested before (and independently of) coarse's
// odometry. Needs W/ingest/ (index.json, session.yaml) and the session's truth/.
#pragma once

#include <string>

namespace hm::test {

struct CoarseFixtureOptions {
  int frame_step;  // use every n-th frame [-]
  double voxel_m;  // first point per voxel, as coarse's output map [m]
};

// Returns the number of map points written.
size_t WriteCoarseFromTruth(const std::string& work_dir, const CoarseFixtureOptions& o);

}  // namespace hm::test
