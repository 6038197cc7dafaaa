// Neighbour counts and PCA normals of map points (stages/export/surfaces.h).
#include "stages/export/surfaces.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hm::exporter {
namespace {

TEST(Surfaces, PlaneGetsItsNormalAndALoneReturnNone) {
  std::vector<Eigen::Vector3d> pts;
  // A tilted plane z = 0.5 x on a 5 cm grid, and one point 1 m above it.
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) pts.emplace_back(0.05 * i, 0.05 * j, 0.025 * i);
  }
  pts.emplace_back(0, 0, 1);
  const PointSurfaces s = EstimateSurfaces(pts, 0.18, 12);
  ASSERT_EQ(s.neighbours.size(), pts.size());
  const Eigen::Vector3f truth = Eigen::Vector3f(-0.5f, 0, 1).normalized();
  const size_t centre = 10 * 21 + 10;
  EXPECT_EQ(s.neighbours[centre], 12);
  EXPECT_GT(std::abs(s.normal[centre].dot(truth)), 0.999f);
  EXPECT_NEAR(s.normal[centre].norm(), 1.0f, 1e-5f);
  EXPECT_EQ(s.neighbours.back(), 1);
  EXPECT_EQ(s.normal.back().squaredNorm(), 0.0f);
}

// The spacing follows the density: the 12th neighbour of a grid point lies 2 spacings away
// (itself, 4 at one spacing, 4 at √2, then 4 at 2), so spacing = 2 s / √12; a point with fewer
// than 12 within the radius has none.
TEST(Surfaces, SpacingFollowsTheDensity) {
  for (double step : {0.005, 0.02}) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) pts.emplace_back(step * i, step * j, 0);
    }
    pts.emplace_back(0, 0, 1);
    const PointSurfaces s = EstimateSurfaces(pts, 0.18, 12);
    EXPECT_NEAR(s.spacing[10 * 21 + 10], 2 * step / std::sqrt(12.0), 1e-6) << step;
    EXPECT_EQ(s.spacing.back(), 0.0f);
  }
}

TEST(Surfaces, LineHasNeighboursButNoNormal) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.05 * i, 0, 0);
  const PointSurfaces s = EstimateSurfaces(pts, 0.18, 12);
  EXPECT_EQ(s.neighbours[10], 7);  // ±3 spacings and itself
  EXPECT_EQ(s.normal[10].squaredNorm(), 0.0f);
  EXPECT_THROW(EstimateSurfaces(pts, 0.18, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hm::exporter
