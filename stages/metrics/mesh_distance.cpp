// Distances to the simulator's true mesh: CGAL AABB tree of triangles, exact closest points;
// the sign says on which side of the closest triangle a point lies.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <stdexcept>

#include "stages/metrics/metrics.h"

namespace hm::metrics {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

}  // namespace

std::vector<double> SignedMeshDistances(const Points& vertices,
                                        const std::vector<Eigen::Vector3i>& faces,
                                        const Points& points, int threads) {
  std::vector<Triangle> tris;
  tris.reserve(faces.size());
  const auto P = [&](int i) {
    if (i < 0 || size_t(i) >= vertices.size()) {
      throw std::invalid_argument("SignedMeshDistances: face index out of range");
    }
    const Eigen::Vector3d& v = vertices[size_t(i)];
    return K::Point_3(v.x(), v.y(), v.z());
  };
  for (const auto& f : faces) {
    const Triangle t(P(f[0]), P(f[1]), P(f[2]));
    if (!t.is_degenerate()) tris.push_back(t);
  }
  if (tris.empty()) throw std::invalid_argument("SignedMeshDistances: the mesh has no triangles");
  AabbTree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  std::vector<double> d(points.size());
  // Queries on a built tree are read-only (CGAL documents them as thread-safe then).
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long i = 0; i < long(points.size()); ++i) {
    const Eigen::Vector3d& p = points[size_t(i)];
    const K::Point_3 q(p.x(), p.y(), p.z());
    const auto [closest, prim] = tree.closest_point_and_primitive(q);
    const K::Vector_3 n = prim->supporting_plane().orthogonal_vector();
    const K::Vector_3 off = q - closest;
    // A point off a triangle's edge has off ⟂ n; it counts as in front (sign +).
    const double dist = std::sqrt(off.squared_length());
    d[size_t(i)] = off * n < 0 ? -dist : dist;
  }
  return d;
}

}  // namespace hm::metrics
