// Tables behind the report's accuracy plots (the paper's Fig. 11c): a top-view grid of the
// point-to-plane error against the registered TLS and a histogram of its magnitude. The
// reference's PCA normals are not oriented, so only |d| and per-cell mean |d| carry meaning
// across surfaces (the signed per-cell mean is kept for a surface seen from one side). Pure: points
// and distances in, CSV text out; metrics_stage.cpp writes the files.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "stages/metrics/metrics.h"

namespace hm::metrics {

std::string ErrorGridCsv(const Points& map, const Accuracy& a, double cell_m) {
  struct Cell {
    size_t n = 0;
    double sum = 0, sum_abs = 0;
  };
  // Ordered by (ix, iy) so that the file does not depend on hashing or threads.
  std::map<std::pair<long, long>, Cell> cells;
  for (size_t i = 0; i < map.size(); ++i) {
    if (!a.inside[i]) continue;
    const long ix = static_cast<long>(std::floor(map[i].x() / cell_m));
    const long iy = static_cast<long>(std::floor(map[i].y() / cell_m));
    Cell& c = cells[{ix, iy}];
    ++c.n;
    c.sum += a.point_to_plane[i];
    c.sum_abs += std::abs(a.point_to_plane[i]);
  }
  std::ostringstream out;
  out << "x_m,y_m,cell_m,n,mean_mm,mean_abs_mm\n";
  for (const auto& [k, c] : cells) {
    out << (k.first + 0.5) * cell_m << "," << (k.second + 0.5) * cell_m << "," << cell_m << ","
        << c.n << "," << 1000 * c.sum / c.n << "," << 1000 * c.sum_abs / c.n << "\n";
  }
  return out.str();
}

std::string ErrorHistogramCsv(const Accuracy& a, double limit_m, double bin_m) {
  const int bins = std::max(1, static_cast<int>(std::ceil(limit_m / bin_m)));
  std::vector<size_t> count(bins, 0);
  for (size_t i = 0; i < a.point_to_plane.size(); ++i) {
    if (!a.inside[i]) continue;
    const int b = static_cast<int>(std::floor(std::abs(a.point_to_plane[i]) / bin_m));
    ++count[std::min(b, bins - 1)];  // the last bin holds the tail
  }
  std::ostringstream out;
  out << "lo_mm,hi_mm,count\n";
  for (int b = 0; b < bins; ++b) {
    out << 1000 * b * bin_m << "," << 1000 * (b + 1) * bin_m << "," << count[b] << "\n";
  }
  return out.str();
}

}  // namespace hm::metrics
