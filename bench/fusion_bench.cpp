// calibrate's exposure fusion on a real bracket (run by hand; docs/BENCHMARKS.md): the whole
// image (the baseline, what calibrate fused before) against the ring's square only, processor
// time of each (all threads) and how the two fused images differ inside the ring.
//   build/bench/fusion_bench U0 V0 RING_MIN_PX RING_MAX_PX FRAME.png [FRAME.png ...]
// e.g. on the demo: the calibration station's state 0 bracket and session.yaml's camera.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/calibrate/outputs.h"
#include "stages/common/options.h"

namespace {

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hm::calibrate;
  if (argc < 6) {
    std::fprintf(stderr, "usage: fusion_bench U0 V0 RING_MIN_PX RING_MAX_PX FRAME.png...\n");
    return 2;
  }
  const double u0 = std::atof(argv[1]), v0 = std::atof(argv[2]);
  const double r_min = std::atof(argv[3]), r_max = std::atof(argv[4]);
  std::vector<Frame> bracket;
  for (int i = 5; i < argc; ++i) bracket.push_back(ReadImage(argv[i]));
  // The defaults of configs/defaults.yaml's calibrate fusion_* keys.
  const FusionOptions whole = hm::DefaultOptions<CalibrateOptions>("calibrate").fusion;
  FusionOptions ring = whole;
  ring.ring_u0 = u0;
  ring.ring_v0 = v0;
  ring.ring_radius_px = r_max;
  const int reps = 3;
  Image8 a, b;
  double t0 = CpuSeconds();
  for (int i = 0; i < reps; ++i) a = FuseExposures(bracket, whole);
  const double t_whole = (CpuSeconds() - t0) / reps;
  t0 = CpuSeconds();
  for (int i = 0; i < reps; ++i) b = FuseExposures(bracket, ring);
  const double t_ring = (CpuSeconds() - t0) / reps;
  size_t n = 0, changed = 0;
  double sum = 0;
  int worst = 0;
  for (int u = 0; u < a.rows; ++u) {
    for (int v = 0; v < a.cols; ++v) {
      const double rho = std::hypot(u - u0, v - v0);
      if (rho < r_min || rho > r_max) continue;
      for (int c = 0; c < a.channels; ++c) {
        const size_t k = (size_t(u) * a.cols + v) * a.channels + c;
        const int d = std::abs(int(a.data[k]) - int(b.data[k]));
        ++n;
        changed += d > 0;
        sum += d;
        worst = std::max(worst, d);
      }
    }
  }
  std::printf("%zu frames %dx%d: whole image %.3f CPU s, ring square %.3f CPU s (%.2fx)\n",
              bracket.size(), a.rows, a.cols, t_whole, t_ring, t_whole / t_ring);
  std::printf("inside the ring: %.4f %% of samples differ, mean |diff| %.4f DN, max %d DN\n",
              100.0 * changed / std::max<size_t>(1, n), sum / std::max<size_t>(1, n), worst);
  return 0;
}
