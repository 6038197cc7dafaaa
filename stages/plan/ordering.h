// The drive between viewpoints: shortest paths on the reachable floor cells (Dijkstra,
// 8-neighbourhood), a visiting order by nearest neighbour from the robot's position, then
// 2-opt until no reversal shortens the open path.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "stages/plan/occupancy.h"

namespace hm::plan {

// Path lengths from `source` to every cell over reachable cells [m] (infinity where
// unreachable); parent[c] is the previous cell on the shortest path (-1 at the source).
std::vector<double> FloorDistances(const FloorGrid& f, int source, std::vector<int>* parent);

struct Route {
  std::vector<int> order;          // indices into the stops, in driving order
  std::vector<double> leg_m;       // path length into each stop of `order` [m]
  double length_m = 0;             // start → last stop [m]
  double nearest_neighbour_m = 0;  // length before 2-opt [m]
  int two_opt_moves = 0;
  std::vector<std::vector<Eigen::Vector2d>> legs;  // cell centres of each leg (for the SVG)
};

// Throws std::invalid_argument when a stop or the start is not on reachable floor.
Route PlanRoute(const FloorGrid& f, const Eigen::Vector2d& start,
                const std::vector<Eigen::Vector2d>& stops);

}  // namespace hm::plan
