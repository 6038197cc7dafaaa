// Viewpoint selection as set cover: which candidate scans, together, cover the ROI's surface
// samples. Greedy with a lazy priority queue (gains only shrink as the cover grows, so a popped
// candidate whose refreshed gain still tops the queue is the true best), each new viewpoint
// required to overlap an already chosen one so that the scans can be registered; then local
// improvement (drop redundant viewpoints, swap one for a better candidate).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hm::plan {

struct SelectionOptions {
  double target_coverage;  // stop once this share of the samples is covered [0..1]
  double min_gain_share;   // stop when the best admissible gain is below this share [0..1]
  double min_overlap;      // a new viewpoint must share ≥ this with one chosen (Overlap) [0..1]
  int max_viewpoints;      // hard limit on the number of viewpoints [-]
  int improvement_rounds;  // passes of drop/swap local improvement [-]
};

struct Selection {
  std::vector<int> chosen;       // candidate indices, in selection order
  int covered = 0;               // samples covered by the chosen set
  int greedy_viewpoints = 0;     // how many the greedy pass chose before local improvement
  int evaluations = 0;           // gain evaluations of the lazy greedy (vs candidates × rounds)
  int dropped = 0, swapped = 0;  // local improvement moves
  bool converged = false;        // target_coverage reached
};

// Shared samples over the smaller of the two sets [0..1]; both inputs sorted.
double Overlap(const std::vector<int>& a, const std::vector<int>& b);

// vis[c] = sorted sample indices covered by candidate c; num_samples = all ROI samples.
Selection SelectViewpoints(const std::vector<std::vector<int>>& vis, int num_samples,
                           const SelectionOptions& o);

// True when the overlap graph of `set` (edge: Overlap ≥ min_overlap) is connected.
bool OverlapConnected(const std::vector<std::vector<int>>& vis, const std::vector<int>& set,
                      double min_overlap);

// Samples covered by the union of `set`.
int CoveredCount(const std::vector<std::vector<int>>& vis, const std::vector<int>& set,
                 int num_samples);

// The baseline: candidates on a square lattice of `step` candidate cells (cells[c] = the
// candidate's lattice index), best of the step² phase offsets by coverage.
struct GridPlan {
  int step = 0;
  std::vector<int> chosen;
  int covered = 0;
};
GridPlan UniformGrid(const std::vector<std::vector<int>>& vis,
                     const std::vector<Eigen::Vector2i>& cells, int step, int num_samples);

}  // namespace hm::plan
