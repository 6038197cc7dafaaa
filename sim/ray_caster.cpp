#include "sim/ray_caster.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <vector>

namespace hm::sim {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 P(const Eigen::Vector3d& v) { return K::Point_3(v.x(), v.y(), v.z()); }
}  // namespace

struct RayCaster::Impl {
  std::vector<Triangle> triangles;
  Tree tree;
};

RayCaster::RayCaster(const Scene& scene) : impl_(std::make_unique<Impl>()), scene_(scene) {
  impl_->triangles.reserve(scene.faces.size());
  for (const auto& f : scene.faces) {
    impl_->triangles.emplace_back(P(scene.vertices[f[0]]), P(scene.vertices[f[1]]),
                                  P(scene.vertices[f[2]]));
  }
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

RayCaster::~RayCaster() = default;

bool RayCaster::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit* hit) const {
  const K::Ray_3 ray(P(origin), K::Vector_3(dir.x(), dir.y(), dir.z()));
  const auto id = impl_->tree.first_intersected_primitive(ray);
  if (!id) return false;
  const int face = int(*id - impl_->triangles.begin());
  // Möller–Trumbore on the winning triangle: CGAL picked it, the exact range is ours so that
  // it is computed the same way for every query.
  const Eigen::Vector3i& f = scene_.faces[face];
  const Eigen::Vector3d& a = scene_.vertices[f[0]];
  const Eigen::Vector3d e1 = scene_.vertices[f[1]] - a, e2 = scene_.vertices[f[2]] - a;
  const Eigen::Vector3d d = dir.normalized();
  const Eigen::Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-15) return false;  // grazing: treated as no return
  const Eigen::Vector3d tv = origin - a;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double s = e2.dot(qv) / det;
  if (!(s > 0)) return false;
  hit->range = s;
  hit->face = face;
  hit->point = origin + s * d;
  Eigen::Vector3d n = e1.cross(e2).normalized();
  if (n.dot(d) > 0) n = -n;
  hit->normal = n;
  return true;
}

double RayCaster::Distance(const Eigen::Vector3d& p, int* face) const {
  const auto res = impl_->tree.closest_point_and_primitive(P(p));
  if (face) *face = int(res.second - impl_->triangles.begin());
  return std::sqrt(CGAL::squared_distance(res.first, P(p)));
}

}  // namespace hm::sim
