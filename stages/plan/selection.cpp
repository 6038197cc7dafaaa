#include "stages/plan/selection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <queue>

namespace hm::plan {

double Overlap(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty() || b.empty()) return 0;
  size_t i = 0, j = 0, shared = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] < b[j]) {
      ++i;
    } else if (b[j] < a[i]) {
      ++j;
    } else {
      ++shared, ++i, ++j;
    }
  }
  return double(shared) / double(std::min(a.size(), b.size()));
}

int CoveredCount(const std::vector<std::vector<int>>& vis, const std::vector<int>& set,
                 int num_samples) {
  std::vector<uint8_t> hit(size_t(num_samples), 0);
  int n = 0;
  for (int c : set) {
    for (int k : vis[size_t(c)]) {
      if (!hit[size_t(k)]) hit[size_t(k)] = 1, ++n;
    }
  }
  return n;
}

bool OverlapConnected(const std::vector<std::vector<int>>& vis, const std::vector<int>& set,
                      double min_overlap) {
  if (set.size() <= 1) return true;
  std::vector<uint8_t> seen(set.size(), 0);
  std::deque<size_t> q{0};
  seen[0] = 1;
  size_t reached = 1;
  while (!q.empty()) {
    const size_t a = q.front();
    q.pop_front();
    for (size_t b = 0; b < set.size(); ++b) {
      if (seen[b] || Overlap(vis[size_t(set[a])], vis[size_t(set[b])]) < min_overlap) continue;
      seen[b] = 1;
      ++reached;
      q.push_back(b);
    }
  }
  return reached == set.size();
}

namespace {

// Gain of candidate c given per-sample cover counts.
int Gain(const std::vector<int>& cov, const std::vector<int>& count) {
  int g = 0;
  for (int k : cov) g += count[size_t(k)] == 0;
  return g;
}

bool Admissible(const std::vector<std::vector<int>>& vis, const std::vector<int>& chosen, int c,
                double min_overlap) {
  if (chosen.empty()) return true;
  for (int v : chosen) {
    if (Overlap(vis[size_t(c)], vis[size_t(v)]) >= min_overlap) return true;
  }
  return false;
}

// One pass of local improvement; returns true when it changed the set.
bool Improve(const std::vector<std::vector<int>>& vis, int num_samples, const SelectionOptions& o,
             Selection* s) {
  std::vector<int> count(size_t(num_samples), 0);
  for (int c : s->chosen) {
    for (int k : vis[size_t(c)]) ++count[size_t(k)];
  }
  const int target = int(std::ceil(o.target_coverage * num_samples));
  // Drop: a viewpoint whose loss keeps the target (or loses nothing) and keeps the graph
  // connected. Try the ones with the least unique coverage first.
  std::vector<std::pair<int, size_t>> unique;
  for (size_t i = 0; i < s->chosen.size(); ++i) {
    int u = 0;
    for (int k : vis[size_t(s->chosen[i])]) u += count[size_t(k)] == 1;
    unique.emplace_back(u, i);
  }
  std::sort(unique.begin(), unique.end());
  for (const auto& [u, i] : unique) {
    const int after = s->covered - u;
    if (s->chosen.size() <= 1 || (u > 0 && after < std::min(s->covered, target))) continue;
    std::vector<int> rest = s->chosen;
    rest.erase(rest.begin() + long(i));
    if (!OverlapConnected(vis, rest, o.min_overlap)) continue;
    s->chosen = rest;
    s->covered = after;
    ++s->dropped;
    return true;
  }
  // Swap: replace one viewpoint by the candidate that covers most together with the others.
  for (size_t i = 0; i < s->chosen.size(); ++i) {
    const std::vector<int>& own = vis[size_t(s->chosen[i])];
    std::vector<uint8_t> mine(size_t(num_samples), 0);
    int u = 0;
    for (int k : own) mine[size_t(k)] = 1, u += count[size_t(k)] == 1;
    int best = -1, best_covered = s->covered;
    for (size_t c = 0; c < vis.size(); ++c) {
      if (std::find(s->chosen.begin(), s->chosen.end(), int(c)) != s->chosen.end()) continue;
      int g = 0;
      for (int k : vis[c]) {
        const int others = count[size_t(k)] - mine[size_t(k)];
        g += others == 0;
      }
      if (s->covered - u + g > best_covered) best = int(c), best_covered = s->covered - u + g;
    }
    if (best < 0) continue;
    std::vector<int> trial = s->chosen;
    trial[i] = best;
    if (!OverlapConnected(vis, trial, o.min_overlap)) continue;
    s->chosen = trial;
    s->covered = best_covered;
    ++s->swapped;
    return true;
  }
  return false;
}

}  // namespace

Selection SelectViewpoints(const std::vector<std::vector<int>>& vis, int num_samples,
                           const SelectionOptions& o) {
  Selection s;
  std::vector<int> count(size_t(num_samples), 0);
  // Max-heap of (stale gain, -candidate): ties go to the lower index (deterministic).
  std::priority_queue<std::pair<int, int>> heap;
  for (size_t c = 0; c < vis.size(); ++c) heap.emplace(int(vis[c].size()), -int(c));
  const double target = o.target_coverage * num_samples;
  const double min_gain = std::max(1.0, o.min_gain_share * num_samples);
  std::vector<std::pair<int, int>> deferred;  // popped but not (yet) overlapping a chosen one
  while (int(s.chosen.size()) < o.max_viewpoints && s.covered < target && !heap.empty()) {
    const int neg_c = heap.top().second;
    heap.pop();
    const int c = -neg_c;
    const int g = Gain(vis[size_t(c)], count);
    ++s.evaluations;
    if (!heap.empty() && std::make_pair(g, neg_c) < heap.top()) {
      heap.emplace(g, neg_c);  // stale: reinsert with the refreshed gain
      continue;
    }
    if (g < min_gain) break;  // g tops every queued key, and keys bound the true gains
    if (!Admissible(vis, s.chosen, c, o.min_overlap)) {
      deferred.emplace_back(g, neg_c);
      continue;
    }
    s.chosen.push_back(c);
    for (int k : vis[size_t(c)]) {
      if (count[size_t(k)]++ == 0) ++s.covered;
    }
    // Overlap only grows with the chosen set: deferred candidates may now qualify.
    for (const auto& d : deferred) heap.push(d);
    deferred.clear();
  }
  s.greedy_viewpoints = int(s.chosen.size());
  for (int r = 0; r < o.improvement_rounds; ++r) {
    if (!Improve(vis, num_samples, o, &s)) break;
  }
  s.converged = s.covered >= target;
  return s;
}

GridPlan UniformGrid(const std::vector<std::vector<int>>& vis,
                     const std::vector<Eigen::Vector2i>& cells, int step, int num_samples) {
  GridPlan best;
  best.step = step;
  best.covered = -1;
  for (int oy = 0; oy < step; ++oy) {
    for (int ox = 0; ox < step; ++ox) {
      std::vector<int> set;
      for (size_t c = 0; c < cells.size(); ++c) {
        const int mx = ((cells[c].x() % step) + step) % step;
        const int my = ((cells[c].y() % step) + step) % step;
        if (mx == ox && my == oy) set.push_back(int(c));
      }
      const int cov = CoveredCount(vis, set, num_samples);
      if (cov > best.covered || (cov == best.covered && set.size() < best.chosen.size())) {
        best.covered = cov;
        best.chosen = set;
      }
    }
  }
  return best;
}

}  // namespace hm::plan
