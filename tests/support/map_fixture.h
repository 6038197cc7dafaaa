// TEST FIXTURE, not a product: a "map" built from a simulated session's station scans placed
// with the simulator's true poses (truth/stations.yaml map_from_lidar). It stands in for the
// fine map while the fine stage has not landed, so that register and metrics can be tested
// against truth. Its points carry the LiDAR's noise but no pose error.
#pragma once

#include <string>

namespace hm::test {

// Reads S/truth/stations.yaml and S/stations/<id>/scans/state_KK.pcd, writes a float64 PLY
// of every point in the map frame, voxel-thinned to one point per `voxel_m` cell when
// voxel_m > 0 (the first point of each cell, so no averaging hides the noise). Returns the
// number of points written. Throws std::runtime_error on a missing file.
size_t WriteStationMapFixture(const std::string& session_dir, const std::string& out_ply,
                              double voxel_m);

}  // namespace hm::test
