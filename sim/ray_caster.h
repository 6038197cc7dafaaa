// Ray casting and closest-point queries on the scene mesh, behind a small interface so that
// CGAL's headers stay in the .cpp: casts on our own BVH, distances on CGAL's AABB tree.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "sim/scene.h"

namespace hm::sim {

struct Hit {
  double range = 0;        // distance along the unit ray [m]
  int face = -1;           // index into Scene::faces
  Eigen::Vector3d point;   // [m]
  Eigen::Vector3d normal;  // unit, facing the ray's origin
};

class RayCaster {
 public:
  // Builds the tree (and the distance-query acceleration) once; queries are then const and
  // safe to run from many threads.
  explicit RayCaster(const Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // First hit of the ray origin + s·dir, s > 0 (dir need not be unit). False when it escapes.
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit) const;
  // The same query answered by CGAL's AABB tree (first_intersected_primitive): the slower
  // reference that tests and bench/raycast_bench compare Cast with.
  bool ReferenceCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit) const;
  // Distance from p to the closest point of the mesh [m]; *face gets that triangle.
  double Distance(const Eigen::Vector3d& p, int* face = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const Scene& scene_;
};

}  // namespace hm::sim
