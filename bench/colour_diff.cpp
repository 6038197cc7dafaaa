// How much two exports' colours differ, point by point: the check beside the colourization's
// timings (docs/BENCHMARKS.md). Both map.ply must hold the same points in the same order (the
// same map, export.spatial_order alike); a point's position must match within 1 mm.
//   build/bench/colour_diff BASELINE/export/map.ply CANDIDATE/export/map.ply
// Prints the coverage of each, the points whose coloured flag differs, and over the points
// coloured in both: the share whose colour changes at all, by more than 2 and 10 DN in some
// channel, and the mean absolute difference per channel [DN].
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "formats/ply.h"

namespace {

const hm::formats::ScalarField& Field(const hm::formats::PointCloud& c, const char* name,
                                      const std::string& path) {
  const hm::formats::ScalarField* f = c.Find(name);
  if (!f) throw std::runtime_error(path + ": no vertex property '" + name + "'");
  return *f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: colour_diff BASELINE.ply CANDIDATE.ply\n");
    return 2;
  }
  try {
    const hm::formats::PointCloud a = hm::formats::ReadPly(argv[1]).cloud;
    const hm::formats::PointCloud b = hm::formats::ReadPly(argv[2]).cloud;
    if (a.size() != b.size()) {
      std::fprintf(stderr, "colour_diff: %zu points in %s, %zu in %s\n", a.size(), argv[1],
                   b.size(), argv[2]);
      return 1;
    }
    const char* ch[3] = {"red", "green", "blue"};
    const hm::formats::ScalarField *fa[3], *fb[3];
    for (int c = 0; c < 3; ++c) {
      fa[c] = &Field(a, ch[c], argv[1]);
      fb[c] = &Field(b, ch[c], argv[2]);
    }
    const auto& ca = Field(a, "colored", argv[1]).values;
    const auto& cb = Field(b, "colored", argv[2]).values;
    size_t col_a = 0, col_b = 0, flag_diff = 0, both = 0, changed = 0, over2 = 0, over10 = 0;
    size_t moved = 0;
    double sum_abs = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      moved += (a.xyz[i] - b.xyz[i]).norm() > 1e-3;
      col_a += ca[i] > 0;
      col_b += cb[i] > 0;
      if ((ca[i] > 0) != (cb[i] > 0)) ++flag_diff;
      if (!(ca[i] > 0 && cb[i] > 0)) continue;
      ++both;
      double worst = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(fa[c]->values[i] - fb[c]->values[i]);
        sum_abs += d;
        worst = std::max(worst, d);
      }
      changed += worst > 0;
      over2 += worst > 2;
      over10 += worst > 10;
    }
    const double n = double(a.size()), nb = std::max<double>(1, double(both));
    std::printf("points %zu (%zu moved > 1 mm)\n", a.size(), moved);
    std::printf(
        "coverage: baseline %.4f %%, candidate %.4f %%; coloured flag differs %zu (%.4f %%)\n",
        100 * col_a / n, 100 * col_b / n, flag_diff, 100 * flag_diff / n);
    std::printf(
        "coloured in both %zu: colour changed %.4f %%, > 2 DN %.4f %%, > 10 DN %.4f %%, "
        "mean |diff| %.4f DN per channel\n",
        both, 100 * changed / nb, 100 * over2 / nb, 100 * over10 / nb, sum_abs / (3 * nb));
    return moved > 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "colour_diff: %s\n", e.what());
    return 1;
  }
}
