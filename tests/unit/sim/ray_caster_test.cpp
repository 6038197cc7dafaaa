// The BVH ray caster against CGAL's AABB tree (ReferenceCast) on the simulator's own scenes:
// the same first hit for random rays from inside and outside the building.
#include "sim/ray_caster.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "sim/config.h"
#include "sim/scene.h"

namespace hm::sim {
namespace {

void CompareOnRandomRays(const Scene& scene, int n, uint32_t seed) {
  const RayCaster caster(scene);
  Eigen::Vector3d lo = scene.vertices[0], hi = lo;
  for (const auto& v : scene.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  int hits = 0, status_differs = 0, range_differs = 0;
  for (int i = 0; i < n; ++i) {
    // Origins over the bounding box grown by 1 m (some outside every wall).
    const Eigen::Vector3d o(lo.x() - 1 + u(rng) * (hi.x() - lo.x() + 2),
                            lo.y() - 1 + u(rng) * (hi.y() - lo.y() + 2),
                            lo.z() + u(rng) * (hi.z() - lo.z()));
    const Eigen::Vector3d d(g(rng), g(rng), g(rng));
    Hit a, b;
    const bool ha = caster.Cast(o, d, &a), hb = caster.ReferenceCast(o, d, &b);
    if (ha != hb) {
      ++status_differs;
      continue;
    }
    if (!ha) continue;
    ++hits;
    // Ties (a ray through a shared edge) may pick either face; the range is the same.
    if (std::abs(a.range - b.range) > 1e-9) ++range_differs;
    if (a.face == b.face) {
      EXPECT_TRUE(a.normal.isApprox(b.normal, 1e-12));
    }
  }
  EXPECT_GT(hits, n / 2);
  EXPECT_EQ(range_differs, 0);
  // A ray exactly along an edge may be a hit for one and grazing for the other.
  EXPECT_LE(status_differs, n / 100000) << "of " << n;
}

TEST(RayCaster, SameFirstHitAsCgalOnTheTinyScene) {
  CompareOnRandomRays(BuildScene(DefaultSimOptions().scene), 200000, 1);
}

TEST(RayCaster, SameFirstHitAsCgalOnTheDemoScene) {
  SceneOptions o = DefaultSimOptions().scene;
  o.rooms_per_side = 3;
  CompareOnRandomRays(BuildScene(o), 200000, 2);
}

// Rays along the axes from a face's plane (the slab test's 0 · inf case) still hit.
TEST(RayCaster, AxisAlignedRaysFromInsideAFloorHit) {
  const Scene scene = BuildScene(DefaultSimOptions().scene);
  const RayCaster caster(scene);
  Eigen::Vector3d lo = scene.vertices[0], hi = lo;
  for (const auto& v : scene.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3d c = (lo + hi) / 2;
  const std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  for (const Eigen::Vector3d& d : dirs) {
    Hit a, b;
    ASSERT_EQ(caster.Cast(c, d, &a), caster.ReferenceCast(c, d, &b)) << d.transpose();
    if (caster.ReferenceCast(c, d, &b)) {
      EXPECT_NEAR(a.range, b.range, 1e-9) << d.transpose();
    }
  }
}

}  // namespace
}  // namespace hm::sim
