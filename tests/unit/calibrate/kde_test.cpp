// The grid KDE (a convolution of the edge image, coarser grid for large bandwidths) against
// the direct kernel sum of eq. (6)–(9); the projection error of eq. (10) on known distances.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stages/calibrate/core.h"
#include "stages/common/camera_model.h"
#include "tests/unit/calibrate/synthetic.h"

namespace hm::calibrate {
namespace {

void ExpectGridMatchesDirect(Kernel kernel, double h, double step_per_bw, double tol) {
  const test::Synthetic s = test::MakeSynthetic(256, 3, 0.0);
  const auto q = EdgePixels(s.camera_edges);
  ASSERT_GT(q.size(), 500u);
  const KdeGrid g = BuildKde(s.camera_edges, h, kernel, step_per_bw);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(20, 230), V(20, 280);
  double worst = 0;
  for (int i = 0; i < 400; ++i) {
    const double u = U(rng), v = V(rng);
    worst = std::max(worst, std::abs(EvaluateKde(g, u, v) - DirectKde(q, u, v, h, kernel)));
  }
  // Relative to the density's peak.
  EXPECT_LT(worst / g.max_value, tol) << "h=" << h << " step=" << g.step;
}

// line_value (the scale of kde_saturation) is the density on a long straight edge of one edge
// point per pixel, for both kernels and on coarse grids too.
TEST(Kde, LineValueIsTheDensityOnAStraightEdge) {
  EdgeSet e{200, 400, {}, {}};
  for (int v = 0; v < 400; ++v) e.q.emplace_back(100.0, double(v));
  // (Epanechnikov from h = 8 px: at 2 px the kernel's sum over whole pixels is 6 % below its
  // integral, a property of the discrete edge set, not of the grid.)
  for (Kernel k : {Kernel::kGaussian, Kernel::kEpanechnikov}) {
    for (double h : {2.0, 8.0, 16.0}) {
      if (k == Kernel::kEpanechnikov && h < 8) continue;
      const KdeGrid g = BuildKde(e, h, k, 0.25);
      EXPECT_NEAR(EvaluateKde(g, 100, 200) / g.line_value, 1.0, 0.03) << "h=" << h;
      EXPECT_NEAR(DirectKde(e.q, 100, 200, h, k) / g.line_value, 1.0, 0.01) << "h=" << h;
    }
  }
}

TEST(Kde, GaussianFineGridMatchesDirectSum) {
  ExpectGridMatchesDirect(Kernel::kGaussian, 2, 0.25, 0.02);
}
TEST(Kde, GaussianCoarseGridMatchesDirectSum) {
  ExpectGridMatchesDirect(Kernel::kGaussian, 16, 0.25, 0.02);
  ExpectGridMatchesDirect(Kernel::kGaussian, 32, 0.25, 0.02);
}
TEST(Kde, EpanechnikovMatchesDirectSum) {
  ExpectGridMatchesDirect(Kernel::kEpanechnikov, 4, 0.25, 0.05);
  ExpectGridMatchesDirect(Kernel::kEpanechnikov, 16, 0.25, 0.05);
}

TEST(Kde, IntegratesToOne) {
  Image8 e;
  e.rows = e.cols = 200;
  e.data.assign(200 * 200, 0);
  e.data[100 * 200 + 100] = e.data[90 * 200 + 120] = 255;
  for (Kernel k : {Kernel::kGaussian, Kernel::kEpanechnikov}) {
    const KdeGrid g = BuildKde(e, 8, k, 0.25);
    double sum = 0;
    for (double v : g.values) sum += v * g.step * g.step;
    EXPECT_NEAR(sum, 1.0, 0.02);
  }
}

TEST(Kde, RejectsEmptyEdgesAndUnknownKernel) {
  Image8 e;
  e.rows = e.cols = 10;
  e.data.assign(100, 0);
  EXPECT_THROW(BuildKde(e, 2, Kernel::kGaussian, 0.25), std::invalid_argument);
  EXPECT_THROW(KernelFromName("box"), std::invalid_argument);
}

TEST(ProjectionError, MeanDistanceToNearestEdgeWithTrim) {
  test::Synthetic s = test::MakeSynthetic(256, 5, 0.0);
  // One vertical edge column at v = 150 inside the ring.
  std::fill(s.camera_edges.data.begin(), s.camera_edges.data.end(), 0);
  for (int u = 0; u < s.camera_edges.rows; ++u)
    s.camera_edges.data[size_t(u) * s.camera_edges.cols + 150] = 255;
  const EdgeDistance d = BuildEdgeDistance(s.camera_edges);
  // Points whose projection lies at v = 150 + 1.5 (and 10 % of them far off).
  formats::Calibration cal = s.truth;
  cal.camera_from_lidar = Eigen::Isometry3d::Identity();
  const RingCamera cam(cal.intrinsics);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 100; ++i) {
    const double u = std::round(cal.intrinsics.u0) + 50 + i % 30, v = i < 90 ? 151.5 : 190.0;
    Eigen::Vector3d ray;
    ASSERT_TRUE(cam.Unproject(Eigen::Vector2d(u, v), &ray));
    p.push_back(3.0 * ray);
  }
  int used = 0;
  const double e = ProjectionError(d, p, cal, 0.1, &used);
  EXPECT_NEAR(e, 1.5, 1e-3);
  EXPECT_EQ(used, 90);
  EXPECT_GT(ProjectionError(d, p, cal, 0.0, &used), 1.5);
}

}  // namespace
}  // namespace hm::calibrate
