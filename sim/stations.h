// Viewpoints of the stationary scans: placed automatically in the region of interest, or read
// from a viewpoint list (`--stations FILE`, e.g. what the planner wrote), and checked against
// the scene so that a station never stands inside furniture or outside the building.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sim/ray_caster.h"
#include "sim/scene.h"
#include "sim/sim_options.h"

namespace hm::sim {

// The region of interest in building coordinates: the first room of the run and, in a
// building with a corridor, the stretch of corridor in front of it (xy polygon, [m]).
std::vector<Eigen::Vector2d> RoiPolygon(const Scene& scene);

// `count` viewpoints in the ROI (building frame), in a fixed order of candidates.
// Throws std::invalid_argument when the ROI has fewer free candidates than `count`.
std::vector<Viewpoint> AutoViewpoints(const Scene& scene, const RayCaster& caster, int count);

// Reads `viewpoints: [{id?, x, y, z, yaw_deg}, ...]` (map frame). Throws
// formats::FormatError naming the file, the line and the field.
std::vector<Viewpoint> ReadViewpoints(const std::string& path);

// Free space around a base position (map or building frame, as the caster's scene): the
// shortest of 16 horizontal rays at 0.3 m height [m]; 0 when a ray escapes the building.
double Clearance(const RayCaster& caster, const Eigen::Vector3d& base);

Eigen::Isometry3d PoseOf(const Viewpoint& v);  // map_from_base of a viewpoint

}  // namespace hm::sim
