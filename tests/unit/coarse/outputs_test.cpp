// The coarse map writer: first point per voxel, across block boundaries and negative indices.
#include "stages/coarse/outputs.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

namespace hm::coarse {
namespace {

TEST(OutputMap, KeepsTheFirstPointOfEachVoxel) {
  // Points spread over ±3 m (negative indices, many 16³ blocks), 5 cm voxels, in two frames.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> a(20000), b(20000);
  for (auto& p : a) p = Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
  for (auto& p : b) p = Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
  const std::vector<float> ia(a.size(), 1.0f), ib(b.size(), 2.0f);
  OutputMap map(0.05);
  map.Add(a, ia, 0);
  map.Add(b, ib, 1);
  // Brute force: the same rule with an ordered set of voxel indices.
  std::set<std::tuple<int32_t, int32_t, int32_t>> seen;
  std::vector<Eigen::Vector3d> expect;
  for (const auto* frame : {&a, &b}) {
    for (const auto& p : *frame) {
      const VoxelKey k = KeyOf(p, 0.05);
      const auto key = std::make_tuple(k.x, k.y, k.z);
      if (seen.insert(key).second) expect.push_back(p);
    }
  }
  ASSERT_EQ(map.size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i) ASSERT_EQ(map.points()[i], expect[i]) << i;
  const formats::PointCloud c = map.ToCloud();
  ASSERT_NE(c.Find("frame"), nullptr);
  EXPECT_EQ(c.Find("frame")->values.front(), 0);
  EXPECT_EQ(c.Find("frame")->values.back(), 1);
  EXPECT_EQ(c.Find("intensity")->values.back(), 2.0);
}

}  // namespace
}  // namespace hm::coarse
