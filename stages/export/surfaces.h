// What the map says about the surface around each point, for the colourization: how many
// points share its neighbourhood (a LiDAR "mixed pixel" return floats alone between a
// foreground edge and the background, and must not hide the background from a camera that
// sees past that edge) and its normal (an inclined surface is resolved worse by an image than
// one facing the camera). Pure algorithm: no files, no options.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hm::exporter {

struct PointSurfaces {
  // Points within the radius, the point itself included, at most k [-].
  std::vector<uint8_t> neighbours;
  // Unit normal (arbitrary sign), or zero where the neighbourhood is not a plane.
  std::vector<Eigen::Vector3f> normal;
  // Local spacing: the distance to the k-th nearest point over √k [m], i.e. the radius of the
  // disc of surface each of k points stands for when k points fill a disc that wide; 0 when
  // fewer than k points lie within the radius (a sparse neighbourhood: the spacing is unknown).
  std::vector<float> spacing;
};

// For every point: its k nearest neighbours within `radius_m` [m] (k ≤ 255) and the normal by
// principal component analysis of them, i.e. the eigenvector of the smallest eigenvalue of
// their covariance, and the local spacing from the k-th distance. A point gets no normal with fewer
// than 5 neighbours or when the smallest eigenvalue exceeds a quarter of the middle one (an edge, a
// corner, a thin object, noise): there a wrong normal would do more harm than none.
PointSurfaces EstimateSurfaces(const std::vector<Eigen::Vector3d>& points, double radius_m, int k);

}  // namespace hm::exporter
