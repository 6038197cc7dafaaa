#include "stages/export/point_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace hm::exporter {
namespace {

// Interleaves the low 21 bits of v with two zero bits between each (a Morton axis).
uint64_t Spread21(uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | v << 32) & 0x1F00000000FFFFull;
  v = (v | v << 16) & 0x1F0000FF0000FFull;
  v = (v | v << 8) & 0x100F00F00F00F00Full;
  v = (v | v << 4) & 0x10C30C30C30C30C3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

template <typename T>
void Permute(const std::vector<size_t>& order, size_t stride, std::vector<T>* v) {
  std::vector<T> out(v->size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < static_cast<int64_t>(order.size()); ++i) {
    for (size_t k = 0; k < stride; ++k) out[size_t(i) * stride + k] = (*v)[order[i] * stride + k];
  }
  v->swap(out);
}

}  // namespace

std::vector<size_t> SpatialOrder(const ExportCloud& c, double step_m) {
  const size_t n = c.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  if (n == 0) return order;
  Eigen::Vector3d lo = c.xyz[0], hi = c.xyz[0];
  for (const auto& p : c.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Coarsen the step until the extent fits the curve's 21 bits per axis.
  double step = step_m;
  while ((hi - lo).maxCoeff() / step >= double(1 << 21)) step *= 2;
  std::vector<uint64_t> key(n);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < static_cast<int64_t>(n); ++i) {
    const Eigen::Vector3d q = ((c.xyz[size_t(i)] - lo) / step).array().floor();
    key[size_t(i)] =
        Spread21(uint64_t(q.x())) | Spread21(uint64_t(q.y())) << 1 | Spread21(uint64_t(q.z())) << 2;
  }
  std::vector<size_t> runs = {0};  // run r spans [runs[r], runs[r + 1])
  for (size_t i = 1; i < n; ++i) {
    if (c.scan_id[i] != c.scan_id[i - 1]) runs.push_back(i);
  }
  runs.push_back(n);
  const int64_t run_count = static_cast<int64_t>(runs.size()) - 1;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t r = 0; r < run_count; ++r) {
    std::sort(order.begin() + long(runs[size_t(r)]), order.begin() + long(runs[size_t(r) + 1]),
              [&](size_t a, size_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  }
  return order;
}

void Reorder(const std::vector<size_t>& order, ExportCloud* c) {
  Permute(order, 1, &c->xyz);
  Permute(order, 1, &c->intensity);
  Permute(order, 1, &c->scan_id);
  Permute(order, 1, &c->time);
  Permute(order, 3, &c->rgb);
  Permute(order, 1, &c->colored);
}

}  // namespace hm::exporter
