// What a stationary 360°×300° scan from a viewpoint covers: a surface sample counts when it is
// in range, outside the blind cone below the scanner, seen at an incidence angle within the
// limit, with an expected point spacing within the required one, and not occluded (ray cast
// through the occupancy grid).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "stages/plan/occupancy.h"
#include "stages/plan/surface.h"

namespace hm::plan {

struct ScannerModel {
  double range_min_m;                // nearer returns are unusable [m]
  double range_max_m;                // usable range [m]
  double blind_cone_half_angle_deg;  // half angle of the unseen cone about straight down [deg]
  double max_incidence_deg;          // largest angle between the ray and the normal [deg]
  double angular_step_deg;           // angular spacing of the scan's points [deg]
  double max_point_spacing_m;        // required point spacing on the surface [m]
  double occlusion_margin_m;         // occupied voxels within margin / cos(incidence) of the
                                     // sample don't occlude (its own surface) [m]
};

// The geometric test (range, FoV, incidence, spacing) without occlusion; `sensor` is the scan
// centre, `n` the surface normal (its sign is ignored: either side faces the sensor).
bool GeometryCovers(const ScannerModel& m, const Eigen::Vector3d& sensor, const Eigen::Vector3d& p,
                    const Eigen::Vector3d& n);

// Expected spacing of neighbouring points at range r and incidence angle i [m]:
// r·Δθ / cos i (the footprint of one angular step stretched along the slope).
double ExpectedSpacing(const ScannerModel& m, double range_m, double incidence_rad);

// For every sensor position, the sorted indices of the samples it covers (OpenMP over sensors).
std::vector<std::vector<int>> ComputeVisibility(const ScannerModel& m, const VoxelGrid& grid,
                                                const std::vector<Eigen::Vector3d>& sensors,
                                                const std::vector<SurfaceSample>& samples);

}  // namespace hm::plan
