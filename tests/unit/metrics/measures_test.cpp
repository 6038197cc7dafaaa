// metrics' core on synthetic clouds with known answers, and C2C against CloudCompare.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "formats/ply.h"
#include "stages/metrics/metrics.h"
#include "tests/support/test_support.h"

namespace hm::metrics {
namespace {

MetricsOptions Defaults() { return DefaultOptions<MetricsOptions>("metrics"); }

// A tilted plane through `origin` spanned by u, v: n points uniform in [0, size]^2 with
// Gaussian noise sigma along the normal.
Points Plane(size_t n, double size, double sigma, uint32_t seed) {
  const Eigen::Vector3d u = Eigen::Vector3d(1, 0, 0.3).normalized();
  const Eigen::Vector3d v = Eigen::Vector3d(0, 1, -0.2).normalized();
  const Eigen::Vector3d w = u.cross(v).normalized();
  const Eigen::Vector3d origin(12.0, -4.0, 1.5);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0, size);
  std::normal_distribution<double> gauss(0, sigma > 0 ? sigma : 1);
  Points p;
  for (size_t i = 0; i < n; ++i) {
    p.push_back(origin + uni(rng) * u + uni(rng) * v + (sigma > 0 ? gauss(rng) : 0.0) * w);
  }
  return p;
}

TEST(Precision, ThicknessOfANoisyPlaneIsFourSigma) {
  const MetricsOptions o = Defaults();
  const double sigma = 0.004;
  const Points reference = Plane(100000, 2.0, 0.0, 1);
  const Points cloud = Plane(60000, 2.0, sigma, 2);
  const Points centres = PlaneCentres(reference, o);
  ASSERT_GT(centres.size(), 30u);
  const Stats s = Summarize(PlaneThickness(cloud, centres, o));
  EXPECT_GT(s.n, 30u);
  // The acceptance: 4 sigma within 5 %.
  EXPECT_NEAR(s.median, 4 * sigma, 0.05 * 4 * sigma);
}

TEST(Precision, PlanesAcrossAFoldFailThePlanarityTest) {
  MetricsOptions o = Defaults();
  o.plane_spacing_m = 0.1;
  o.plane_radius_m = 0.1;
  // Floor z = 0 and wall x = 0 meeting along the y axis, 1 m x 1 m each.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  Points floor, corner;
  for (int i = 0; i < 40000; ++i) floor.push_back({uni(rng), uni(rng), 0});
  corner = floor;
  for (int i = 0; i < 40000; ++i) corner.push_back({0, uni(rng), uni(rng)});
  const Points one = PlaneCentres(floor, o);
  const Points two = PlaneCentres(corner, o);
  // Two sheets give twice the candidates of one; those whose ball reaches across the fold
  // are rejected, and no kept centre lies close to the fold.
  EXPECT_LT(two.size(), 2 * one.size());
  for (const auto& c : two) EXPECT_FALSE(c.x() < 0.04 && c.z() < 0.04) << c.transpose();
}

TEST(Accuracy, PointToPlaneOfGaussianNoiseIsSigmaSqrtTwoOverPi) {
  MetricsOptions o = Defaults();
  o.max_distance_m = 1.0;
  const double sigma = 0.003;
  const Accuracy a = MeasureAccuracy(Plane(20000, 2.0, sigma, 5), Plane(200000, 2.0, 0.0, 6), o);
  const Stats s = Summarize(a.point_to_plane);
  EXPECT_NEAR(s.mean_abs, sigma * std::sqrt(2 / M_PI), 0.05 * sigma);
  EXPECT_NEAR(s.rmse, sigma, 0.05 * sigma);
}

// A map 12.5 mm noisy (the simulator's range noise) and shifted 2 mm along the normal: every
// point is ~10 mm off, but the surface is 2 mm off, which PlaneOffsets must see.
TEST(Accuracy, SurfaceOffsetSeesAShiftBelowThePointNoise) {
  MetricsOptions o = Defaults();
  const double sigma = 0.0125, shift = 0.002;
  const Eigen::Vector3d w =
      Eigen::Vector3d(1, 0, 0.3).normalized().cross(Eigen::Vector3d(0, 1, -0.2).normalized());
  Points map = Plane(400000, 2.0, sigma, 7);
  for (auto& p : map) p += shift * w.normalized();  // the normal of Plane()
  const Points reference = Plane(200000, 2.0, 0.0, 8);
  const Points centres = PlaneCentres(reference, o);
  const std::vector<double> off = PlaneOffsets(map, reference, centres, o);
  std::vector<double> mag;  // the reference normal is unoriented: magnitudes only
  for (double x : off) mag.push_back(std::abs(x));
  const Stats s = Summarize(mag);
  ASSERT_GT(s.n, 30u);
  // ~3 000 points per 0.1 m disc: the noise of one offset is ~0.23 mm.
  EXPECT_NEAR(s.mean, shift, 0.2e-3);
  EXPECT_NEAR(s.median, shift, 0.2e-3);
  const Accuracy a = MeasureAccuracy(map, reference, o);
  EXPECT_GT(Summarize(a.point_to_plane).mean_abs, 4 * shift);  // the per-point figure cannot
}

TEST(Accuracy, SignedMeshDistancesOfPointsAboveASquare) {
  const Points v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3i> f = {{0, 1, 2}, {0, 2, 3}};
  const auto d = SignedMeshDistances(v, f, {{0.5, 0.5, 0.02}, {0.2, 0.7, -0.005}, {2, 0.5, 0}}, 1);
  EXPECT_NEAR(d[0], 0.02, 1e-12);    // above: the normal (0, 0, 1) side
  EXPECT_NEAR(d[1], -0.005, 1e-12);  // below
  EXPECT_NEAR(d[2], 1.0, 1e-12);     // beside the square, in its plane: + by convention
  // Flipping the winding flips the sign.
  const std::vector<Eigen::Vector3i> g = {{0, 2, 1}, {0, 3, 2}};
  EXPECT_NEAR(SignedMeshDistances(v, g, {{0.5, 0.5, 0.02}}, 1)[0], -0.02, 1e-12);
}

TEST(Stats, QuartilesAndMoments) {
  const Stats s = Summarize({-2, 1, 2, 3, 4});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 1.6);
  EXPECT_DOUBLE_EQ(s.mean_abs, 2.4);
  EXPECT_DOUBLE_EQ(s.median, 2);
  EXPECT_DOUBLE_EQ(s.q1, 1);
  EXPECT_DOUBLE_EQ(s.q3, 3);
  EXPECT_NEAR(s.p90, 3.6, 1e-12);
  EXPECT_NEAR(s.rmse, std::sqrt(34.0 / 5), 1e-12);
}

// Our C2C against CloudCompare's on the same clouds: a noisy wavy sheet against a sparse one,
// so that nearest neighbours are neither trivial nor all equal.
TEST(Accuracy, CloudToCloudMatchesCloudCompare) {
  test::TempDir d("metrics-cc");
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(0, 1.5);
  std::normal_distribution<double> n(0, 0.004);
  const auto sheet = [](double x, double y) { return 0.05 * std::sin(3 * x) * std::cos(2 * y); };
  formats::PointCloud a, b;
  a.position_type = b.position_type = formats::ScalarType::kFloat64;
  for (int i = 0; i < 5000; ++i) {
    const double x = uni(rng), y = uni(rng);
    a.xyz.push_back({x, y, sheet(x, y) + n(rng)});
  }
  for (int i = 0; i < 20000; ++i) {
    const double x = uni(rng), y = uni(rng);
    b.xyz.push_back({x, y, sheet(x, y)});
  }
  formats::WritePly(d / "a.ply", a);
  formats::WritePly(d / "b.ply", b);
  const auto r = test::RunCommand(
      "cd " + d.path() +
      " && QT_QPA_PLATFORM=offscreen CloudCompare -SILENT -AUTO_SAVE ON -C_EXPORT_FMT PLY "
      "-NO_TIMESTAMP -O a.ply -O b.ply -C2C_DIST");
  ASSERT_EQ(r.exit_code, 0) << "CloudCompare (Debian package cloudcompare) is required:\n"
                            << r.output;
  const formats::PlyData cc = formats::ReadPly(d / "a_C2C_DIST.ply");
  const formats::ScalarField* f = cc.cloud.Find("scalar_C2C_absolute_distances");
  ASSERT_NE(f, nullptr);
  const Stats theirs = Summarize(f->values);
  MetricsOptions o = Defaults();
  o.max_distance_m = 10;
  const Accuracy ours = MeasureAccuracy(a.xyz, b.xyz, o);
  const Stats mine = Summarize(ours.c2c);
  ASSERT_EQ(theirs.n, mine.n);
  EXPECT_NEAR(mine.mean, theirs.mean, 1e-4);  // the acceptance: 0.1 mm
  EXPECT_NEAR(mine.sigma, theirs.sigma, 1e-4);
  EXPECT_GT(mine.mean, 0.001);  // not a trivial comparison
}

}  // namespace
}  // namespace hm::metrics
