// Unit tests of the plan core: voxel ray casting, floor reachability, the scanner model, the
// lazy greedy set cover (against a plain greedy and a brute-force optimum) and the route.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "stages/plan/occupancy.h"
#include "stages/plan/ordering.h"
#include "stages/plan/selection.h"
#include "stages/plan/surface.h"
#include "stages/plan/visibility.h"

namespace hm::plan {
namespace {

VoxelGrid EmptyGrid() {
  return VoxelGrid(Eigen::Vector3d::Zero(), Eigen::Vector3i(50, 50, 20), 0.1);
}

TEST(VoxelGrid, BlockedOnlyByOccupiedVoxelsBeforeTheStopDistance) {
  VoxelGrid g = EmptyGrid();
  const Eigen::Vector3d a(0.55, 2.55, 0.55), b(4.55, 2.55, 0.55);
  EXPECT_FALSE(g.Blocked(a, b, 0.0));
  g.Set(g.IndexOf({2.5, 2.55, 0.55}), Voxel::kOccupied);
  EXPECT_TRUE(g.Blocked(a, b, 0.0));
  EXPECT_TRUE(g.Blocked(b, a, 0.0));
  // An obstacle in the last stop_m of the segment does not count.
  EXPECT_FALSE(g.Blocked(a, {2.6, 2.55, 0.55}, 0.3));
  // A diagonal ray passes next to it.
  EXPECT_FALSE(g.Blocked(a, {4.55, 4.55, 0.55}, 0.0));
}

TEST(Occupancy, RaysCarveFreeSpaceAndPointsOccupy) {
  std::vector<Eigen::Vector3d> pts, origins;
  for (int i = 0; i < 20; ++i) {  // a wall at x = 3 seen from (0.5, 1, 0.5)
    pts.emplace_back(3.0, 0.1 * i, 0.5);
    origins.emplace_back(0.5, 1.0, 0.5);
  }
  const VoxelGrid g = BuildOccupancy(pts, origins, {0.1, 1, 0.1, 0.3});
  EXPECT_EQ(g.At(g.IndexOf({3.0, 1.0, 0.5})), Voxel::kOccupied);
  EXPECT_EQ(g.At(g.IndexOf({1.5, 1.0, 0.5})), Voxel::kFree);
  EXPECT_EQ(g.At(g.IndexOf({3.2, 1.0, 0.5})), Voxel::kUnknown);  // behind the wall
}

TEST(Floor, WallSplitsTheFloorAndFootprintKeepsClear) {
  // Free space everywhere in a 5 × 5 m box, a full-height wall at x ≈ 2.5 with no door.
  VoxelGrid g = EmptyGrid();
  for (int z = 0; z < 20; ++z) {
    for (int y = 0; y < 50; ++y) {
      for (int x = 0; x < 50; ++x) g.Set({x, y, z}, x == 25 ? Voxel::kOccupied : Voxel::kFree);
    }
  }
  const FloorGrid f = BuildFloor(g, {{1.0, 2.5, 0.0}}, {0.0, 0.1, 1.0, 0.3});
  EXPECT_EQ(f.seeds, 1);
  EXPECT_TRUE(f.Reachable({1.0, 1.0}));
  EXPECT_FALSE(f.Reachable({4.0, 2.5}));   // other side of the wall
  EXPECT_FALSE(f.Reachable({2.35, 2.5}));  // closer than the footprint to the wall
  EXPECT_TRUE(f.Reachable({2.0, 2.5}));
  EXPECT_FALSE(f.Reachable({0.1, 2.5}));  // the grid's edge: columns beyond are unseen
}

TEST(Floor, ADoorNarrowerThanTheFootprintIsPassableWhereTheRunDroveThrough) {
  // A wall at x ≈ 2.5 with a 0.5 m gap at y 2.3..2.8; footprint radius 0.3 m (0.6 m wide).
  VoxelGrid g = EmptyGrid();
  for (int z = 0; z < 20; ++z) {
    for (int y = 0; y < 50; ++y) {
      for (int x = 0; x < 50; ++x) {
        const bool wall = x == 25 && (y < 23 || y >= 28);
        g.Set({x, y, z}, wall ? Voxel::kOccupied : Voxel::kFree);
      }
    }
  }
  const FloorOptions o{0.0, 0.1, 1.0, 0.3};
  const FloorGrid parked = BuildFloor(g, {{1.0, 2.5, 0.0}}, o);
  EXPECT_FALSE(parked.Reachable({4.0, 2.5}));  // the footprint does not fit the gap
  const FloorGrid driven = BuildFloor(g, {{1.0, 2.55, 0.0}, {4.0, 2.55, 0.0}}, o);
  EXPECT_TRUE(driven.Reachable({4.0, 1.0}));    // the run went through: the far side connects
  EXPECT_TRUE(driven.Reachable({2.55, 2.55}));  // the doorway itself, driven
  EXPECT_FALSE(driven.StandOn({2.55, 2.55}));   // but no viewpoint in it
  EXPECT_TRUE(driven.StandOn({4.0, 1.0}));
}

ScannerModel Model() { return {0.5, 15, 30, 70, 0.1, 0.03, 0.15}; }

TEST(Scanner, RangeBlindConeIncidenceAndSpacing) {
  const ScannerModel m = Model();
  const Eigen::Vector3d o(0, 0, 1.0), up(0, 0, 1);
  EXPECT_TRUE(GeometryCovers(m, o, {2, 0, 0}, up));     // floor 2 m away: 63° from straight down
  EXPECT_FALSE(GeometryCovers(m, o, {0.3, 0, 0}, up));  // 17° from straight down: blind cone
  EXPECT_FALSE(GeometryCovers(m, o, {0, 0, 0.7}, up));  // nearer than range_min
  // Incidence on the floor: atan(x / 1) ≤ 70° ⇒ x ≤ 2.75 m.
  EXPECT_TRUE(GeometryCovers(m, o, {2.7, 0, 0}, up));
  EXPECT_FALSE(GeometryCovers(m, o, {2.8, 0, 0}, up));
  // Spacing on a wall seen head-on: r · 0.1° ≤ 3 cm ⇒ r ≤ 17.2 m, but range_max is 15.
  const Eigen::Vector3d wall(-1, 0, 0);
  EXPECT_TRUE(GeometryCovers(m, o, {14.9, 0, 1}, wall));
  EXPECT_FALSE(GeometryCovers(m, o, {15.1, 0, 1}, wall));
  // At 60° incidence: r ≤ 17.2 · cos 60° = 8.6 m.
  const Eigen::Vector3d tilted(-std::cos(M_PI / 3), -std::sin(M_PI / 3), 0);
  EXPECT_TRUE(GeometryCovers(m, o, {8.5, 0, 1}, tilted));
  EXPECT_FALSE(GeometryCovers(m, o, {8.7, 0, 1}, tilted));
  EXPECT_NEAR(ExpectedSpacing(m, 10, 0), 10 * 0.1 * M_PI / 180, 1e-12);
}

TEST(Visibility, OccludedSamplesAreNotCovered) {
  VoxelGrid g = EmptyGrid();
  std::vector<SurfaceSample> s(2);
  s[0].p = {4.0, 1.0, 1.0};
  s[0].n = {-1, 0, 0};
  s[1].p = {4.0, 3.0, 1.0};
  s[1].n = {-1, 0, 0};
  for (int z = 5; z < 15; ++z) g.Set(g.IndexOf({2.0, 3.0, z * 0.1}), Voxel::kOccupied);
  for (int z = 5; z < 15; ++z) g.Set(g.IndexOf({2.0, 2.95, z * 0.1}), Voxel::kOccupied);
  const auto vis = ComputeVisibility(Model(), g, {{0.5, 1.0, 1.0}, {0.5, 3.0, 1.0}}, s);
  EXPECT_EQ(vis[0], std::vector<int>({0, 1}));
  EXPECT_EQ(vis[1], std::vector<int>({0}));  // the pillar hides sample 1
}

std::vector<std::vector<int>> RandomInstance(int candidates, int samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<int>> vis(static_cast<size_t>(candidates));
  for (auto& v : vis) {
    const int c = int(rng() % unsigned(samples));  // a contiguous-ish neighbourhood
    for (int k = 0; k < samples; ++k) {
      if (std::abs(k - c) < 12 && rng() % 4 != 0) v.push_back(k);
    }
  }
  return vis;
}

// The textbook greedy: recompute every gain each round.
std::vector<int> PlainGreedy(const std::vector<std::vector<int>>& vis, int n, int rounds) {
  std::vector<int> count(size_t(n), 0), chosen;
  for (int r = 0; r < rounds; ++r) {
    int best = -1, best_gain = 0;
    for (size_t c = 0; c < vis.size(); ++c) {
      int g = 0;
      for (int k : vis[c]) g += count[size_t(k)] == 0;
      if (g > best_gain) best = int(c), best_gain = g;
    }
    if (best < 0) break;
    chosen.push_back(best);
    for (int k : vis[size_t(best)]) ++count[size_t(k)];
  }
  return chosen;
}

TEST(Selection, LazyGreedyEqualsPlainGreedyWithFewerEvaluations) {
  const int n = 200;
  const auto vis = RandomInstance(60, n, 7);
  const SelectionOptions o{1.0, 0.0, 0.0, 1000, 0};
  const Selection s = SelectViewpoints(vis, n, o);
  const std::vector<int> plain = PlainGreedy(vis, n, 1000);
  EXPECT_EQ(s.chosen, plain);
  EXPECT_EQ(s.covered, CoveredCount(vis, s.chosen, n));
  EXPECT_LT(s.evaluations, int(vis.size() * plain.size()));
}

TEST(Selection, EveryNewViewpointOverlapsAChosenOne) {
  const int n = 200;
  const auto vis = RandomInstance(80, n, 3);
  const SelectionOptions o{0.95, 0.0, 0.3, 1000, 0};
  const Selection s = SelectViewpoints(vis, n, o);
  ASSERT_GE(s.chosen.size(), 3u);
  for (size_t i = 1; i < s.chosen.size(); ++i) {
    double best = 0;
    for (size_t j = 0; j < i; ++j)
      best = std::max(best, Overlap(vis[size_t(s.chosen[i])], vis[size_t(s.chosen[j])]));
    EXPECT_GE(best, 0.3) << "viewpoint " << i;
  }
  EXPECT_TRUE(OverlapConnected(vis, s.chosen, 0.3));
}

TEST(Selection, LocalImprovementDropsAViewpointMadeRedundant) {
  // Greedy takes the big middle set first; the two ends taken next make it redundant.
  const int n = 10;
  const std::vector<std::vector<int>> vis = {{2, 3, 4, 5, 6, 7}, {0, 1, 2, 3, 4}, {5, 6, 7, 8, 9}};
  const Selection plain = SelectViewpoints(vis, n, {1.0, 0.0, 0.0, 10, 0});
  const Selection improved = SelectViewpoints(vis, n, {1.0, 0.0, 0.0, 10, 20});
  EXPECT_EQ(plain.chosen, std::vector<int>({0, 1, 2}));
  EXPECT_EQ(improved.covered, n);
  EXPECT_EQ(improved.chosen, std::vector<int>({1, 2}));
  EXPECT_EQ(improved.dropped, 1);
  // With the overlap constraint the ends alone are disconnected ({0..4} ∩ {5..9} = ∅): kept.
  const Selection constrained = SelectViewpoints(vis, n, {1.0, 0.0, 0.3, 10, 20});
  EXPECT_EQ(constrained.chosen.size(), 3u);
  EXPECT_TRUE(OverlapConnected(vis, constrained.chosen, 0.3));
}

TEST(Route, TwoOptNeverLongerThanNearestNeighbourAndPathsAvoidWalls) {
  VoxelGrid g = EmptyGrid();
  for (int z = 0; z < 20; ++z) {
    for (int y = 0; y < 50; ++y) {
      for (int x = 0; x < 50; ++x) {
        const bool wall = x == 25 && y < 40;  // a wall with a gap at the top
        g.Set({x, y, z}, wall ? Voxel::kOccupied : Voxel::kFree);
      }
    }
  }
  const FloorGrid f = BuildFloor(g, {{1.0, 1.0, 0.0}}, {0.0, 0.1, 1.0, 0.2});
  const std::vector<Eigen::Vector2d> stops = {{4.0, 1.0}, {1.0, 4.0}, {4.0, 4.0}, {2.0, 2.0}};
  const Route r = PlanRoute(f, {1.0, 1.0}, stops);
  ASSERT_EQ(r.order.size(), 4u);
  EXPECT_LE(r.length_m, r.nearest_neighbour_m + 1e-9);
  // Through the gap: (1, 1) → (4, 1) is much longer than 3 m.
  std::vector<int> parent;
  const auto d = FloorDistances(f, f.CellOf({1.0, 1.0}), &parent);
  EXPECT_GT(d[size_t(f.CellOf({4.0, 1.0}))], 6.0);
  for (const auto& leg : r.legs) {
    for (const auto& q : leg) EXPECT_TRUE(f.Reachable(q));
  }
}

TEST(Surface, SamplesCarryPlaneNormalsFacingTheSensor) {
  std::vector<Eigen::Vector3d> pts, origins;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 30; ++j) {
      pts.emplace_back(2.0, 0.05 * i, 0.05 * j);
      origins.emplace_back(0.0, 1.0, 0.7);
    }
  }
  RoiPrism roi{{{0, 0}, {3, 0}, {3, 3}, {0, 3}}, 0.0, 3.0};
  const auto s = SampleSurface(pts, origins, roi, {0.2, 3, 0.25});
  ASSERT_GT(s.size(), 20u);
  for (const auto& q : s) {
    EXPECT_NEAR(q.n.x(), -1.0, 1e-6);
    EXPECT_NEAR(q.p.x(), 2.0, 1e-9);
  }
  EXPECT_FALSE(roi.Contains({4, 1, 1}));
  EXPECT_NEAR(DistanceToPolygon(roi.polygon, {5, 1}), 2.0, 1e-12);
}

}  // namespace
}  // namespace hm::plan
