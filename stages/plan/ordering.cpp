#include "stages/plan/ordering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace hm::plan {

std::vector<double> FloorDistances(const FloorGrid& f, int source, std::vector<int>* parent) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(f.reachable.size(), inf);
  parent->assign(f.reachable.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[size_t(source)] = 0;
  q.emplace(0.0, source);
  while (!q.empty()) {
    const auto [d, c] = q.top();
    q.pop();
    if (d > dist[size_t(c)]) continue;
    const int cx = c % f.nx, cy = c / f.nx;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !f.Valid(cx + dx, cy + dy)) continue;
        const int j = f.Id(cx + dx, cy + dy);
        if (!f.reachable[size_t(j)]) continue;
        const double nd = d + f.cell_m * std::hypot(dx, dy);
        if (nd < dist[size_t(j)]) {
          dist[size_t(j)] = nd;
          (*parent)[size_t(j)] = c;
          q.emplace(nd, j);
        }
      }
    }
  }
  return dist;
}

namespace {

// Length of the open path start → order[0] → ... with node 0 = start, stop i = node i + 1.
double PathLength(const std::vector<std::vector<double>>& D, const std::vector<int>& order) {
  double len = 0;
  int prev = 0;
  for (int s : order) {
    len += D[size_t(prev)][size_t(s + 1)];
    prev = s + 1;
  }
  return len;
}

}  // namespace

Route PlanRoute(const FloorGrid& f, const Eigen::Vector2d& start,
                const std::vector<Eigen::Vector2d>& stops) {
  std::vector<int> cells{f.CellOf(start)};
  for (const auto& s : stops) cells.push_back(f.CellOf(s));
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < 0 || !f.reachable[size_t(cells[i])]) {
      throw std::invalid_argument(i == 0 ? "route: the start is not on reachable floor"
                                         : "route: stop " + std::to_string(i - 1) +
                                               " is not on reachable floor");
    }
  }
  const size_t n = cells.size();
  std::vector<std::vector<double>> D(n, std::vector<double>(n, 0));
  std::vector<std::vector<int>> parents(n);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double> d = FloorDistances(f, cells[i], &parents[i]);
    for (size_t j = 0; j < n; ++j) {
      D[i][j] = d[size_t(cells[j])];
      if (!std::isfinite(D[i][j])) {
        throw std::invalid_argument(
            "route: stop " + std::to_string(j) + " is not connected to " +
            (i == 0 ? std::string("the start") : "stop " + std::to_string(i - 1)) +
            " on the floor grid");
      }
    }
  }
  Route r;
  // Nearest neighbour from the start.
  std::vector<uint8_t> used(stops.size(), 0);
  int prev = 0;
  for (size_t k = 0; k < stops.size(); ++k) {
    int best = -1;
    for (size_t s = 0; s < stops.size(); ++s) {
      if (!used[s] && (best < 0 || D[size_t(prev)][s + 1] < D[size_t(prev)][size_t(best) + 1])) {
        best = int(s);
      }
    }
    used[size_t(best)] = 1;
    r.order.push_back(best);
    prev = best + 1;
  }
  r.nearest_neighbour_m = PathLength(D, r.order);
  // 2-opt on the open path: reverse order[i..j] while that shortens it.
  double len = r.nearest_neighbour_m;
  for (bool improved = true; improved;) {
    improved = false;
    for (size_t i = 0; i + 1 < r.order.size(); ++i) {
      for (size_t j = i + 1; j < r.order.size(); ++j) {
        std::vector<int> trial = r.order;
        std::reverse(trial.begin() + long(i), trial.begin() + long(j) + 1);
        const double l = PathLength(D, trial);
        if (l < len - 1e-9) {
          r.order = trial;
          len = l;
          ++r.two_opt_moves;
          improved = true;
        }
      }
    }
  }
  r.length_m = len;
  // Legs as cell chains, from each stop's Dijkstra tree.
  prev = 0;
  for (int s : r.order) {
    r.leg_m.push_back(D[size_t(prev)][size_t(s) + 1]);
    std::vector<Eigen::Vector2d> leg;
    for (int c = cells[size_t(s) + 1]; c >= 0; c = parents[size_t(prev)][size_t(c)]) {
      leg.push_back(f.CenterOf(c));
    }
    std::reverse(leg.begin(), leg.end());
    r.legs.push_back(leg);
    prev = s + 1;
  }
  return r;
}

}  // namespace hm::plan
