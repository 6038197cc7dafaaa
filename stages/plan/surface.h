// Surface samples of the region of interest, taken from the coarse map: one sample per cell of
// `spacing_m` that holds enough map points inside the ROI prism (polygon × z range), at the
// points' centroid, with a PCA normal turned towards the sensors that saw it.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hm::plan {

struct RoiPrism {
  std::vector<Eigen::Vector2d> polygon;  // map frame xy, ≥ 3 vertices [m]
  double z_min = 0, z_max = 0;           // [m]
  bool Contains(const Eigen::Vector3d& p) const;
};

// Distance from p to the polygon's area (0 inside; InPolygon in stages/common/geometry.h) [m].
double DistanceToPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

struct SurfaceOptions {
  double spacing_m;        // edge of the sampling cells [m]
  int min_points;          // map points a cell needs to become a sample [-]
  double normal_radius_m;  // map points within this radius of a sample fit its normal [m]
};

struct SurfaceSample {
  Eigen::Vector3d p;  // centroid [m]
  Eigen::Vector3d n;  // unit normal, towards the side the mobile run saw [-]
  int points = 0;     // map points of the cell
};

std::vector<SurfaceSample> SampleSurface(const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<Eigen::Vector3d>& origins,
                                         const RoiPrism& roi, const SurfaceOptions& o);

}  // namespace hm::plan
