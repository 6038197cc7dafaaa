// The k-d tree behind GICP's neighbourhoods, against brute force (stages/common/kdtree.h).
#include "stages/common/kdtree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

namespace hm {
namespace {

TEST(KdTree3d, MatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
  pts.push_back(pts[10]);  // duplicates must not break the split
  const KdTree3d tree(pts, 8);
  ASSERT_EQ(tree.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(tree.points()[i], pts[static_cast<size_t>(tree.leaf_order()[i])]);
  }
  for (int trial = 0; trial < 200; ++trial) {
    // Every other query sits just off a cloud point, where the leaf shortcut applies.
    const Eigen::Vector3d q = trial % 2 == 0 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                                             : pts[static_cast<size_t>(trial)] +
                                                   0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    // Indices are positions in the tree's leaf-ordered copy of the points.
    std::vector<double> d(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) d[i] = (tree.points()[i] - q).squaredNorm();
    std::vector<double> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    int idx = -1;
    double sq = 0.0;
    ASSERT_TRUE(tree.Nearest(q, 1e9, -1, &idx, &sq));
    EXPECT_DOUBLE_EQ(sq, sorted[0]);
    EXPECT_DOUBLE_EQ(d[static_cast<size_t>(idx)], sorted[0]);
    // A hint that is not the answer must not change it.
    const int hint = trial * 13 % static_cast<int>(pts.size());
    ASSERT_TRUE(tree.Nearest(q, 1e9, hint, &idx, &sq));
    EXPECT_DOUBLE_EQ(d[static_cast<size_t>(idx)], sorted[0]);
    EXPECT_FALSE(tree.Nearest(q, sorted[0] * 0.999, hint, &idx, &sq));
    // Nor a close one (the runner-up), which takes the leaf-only shortcut when it can.
    const int second = static_cast<int>(std::find(d.begin(), d.end(), sorted[1]) - d.begin());
    ASSERT_TRUE(tree.Nearest(q, 1e9, second, &idx, &sq));
    EXPECT_DOUBLE_EQ(sq, sorted[0]);
    int k_idx[15];
    double k_sq[15];
    ASSERT_EQ(tree.KNearest(q, 15, 1e9, k_idx, k_sq), 15);
    for (int j = 0; j < 15; ++j) {
      EXPECT_DOUBLE_EQ(k_sq[j], sorted[static_cast<size_t>(j)]);
      EXPECT_DOUBLE_EQ(d[static_cast<size_t>(k_idx[j])], k_sq[j]);
    }
  }
}

TEST(KdTree3d, RadiusMatchesBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Vector3d> pts(2000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const KdTree3d tree(pts, 12);
  ASSERT_EQ(tree.leaf_begin(0), 0);
  ASSERT_EQ(tree.leaf_begin(tree.num_leaves()), static_cast<int>(pts.size()));
  for (int l = 0; l < tree.num_leaves(); ++l) {
    ASSERT_LT(tree.leaf_begin(l), tree.leaf_begin(l + 1));
    ASSERT_LE(tree.leaf_begin(l + 1) - tree.leaf_begin(l), 12);
  }
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    const double r2 = 0.05 * (trial + 1);
    std::vector<int> got;
    tree.Radius(q, r2, &got);
    std::sort(got.begin(), got.end());
    std::vector<int> want;
    for (size_t i = 0; i < tree.size(); ++i) {
      if ((tree.points()[i] - q).squaredNorm() < r2) want.push_back(static_cast<int>(i));
    }
    EXPECT_EQ(got, want);
  }
}

// A GicpCloud hands its k-neighbour graph to the tree; the graph walk that then answers most
// hinted queries must return the same nearest point as brute force, from any hint.

}  // namespace
}  // namespace hm
