// The selections metrics' figures rest on: the planes every map is measured on, planes.csv,
// and the regular stride of the accuracy points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "stages/metrics/metrics.h"

namespace hm::metrics {
namespace {

MetricsOptions Defaults() { return DefaultOptions<MetricsOptions>("metrics"); }

// Points uniform on the square [x0, x0 + size] × [0, size] of the plane z = 0.
Points Square(double x0, double size, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, size);
  Points p;
  for (size_t i = 0; i < n; ++i) p.push_back({x0 + u(rng), u(rng), 0.0});
  return p;
}

TEST(MeasurePlanes, CommonPlanesAreThoseEveryMapCovers) {
  MetricsOptions o = Defaults();
  o.plane_spacing_m = o.plane_radius_m = 0.1;
  const Points reference = Square(0, 2, 80000, 1);
  const Points full = Square(0, 2, 40000, 2);
  const Points half = Square(0, 1, 20000, 3);  // covers x < 1 only
  const PlaneTable t = MeasurePlanes({&full, &half}, {}, reference, o);
  ASSERT_GT(t.centres.size(), 100u);
  ASSERT_EQ(t.thickness.size(), 2u);
  EXPECT_TRUE(t.offset.empty());  // no TLS: no offsets
  size_t full_planes = 0;
  for (double v : t.thickness[0]) full_planes += std::isfinite(v) ? 1 : 0;
  ASSERT_FALSE(t.common.empty());
  EXPECT_LT(t.common.size(), full_planes);  // the half map limits the common planes
  for (size_t i : t.common) {
    EXPECT_TRUE(std::isfinite(t.thickness[0][i]) && std::isfinite(t.thickness[1][i]));
    EXPECT_LT(t.centres[i].x(), 1.0 + o.plane_radius_m);
  }
  EXPECT_EQ(t.common_thickness[0].size(), t.common.size());
  EXPECT_EQ(t.common_thickness[1].size(), t.common.size());

  // planes.csv: a header and one row per common plane; a flat noiseless plane is 0 mm thick.
  std::istringstream csv(PlanesCsv({"a", "b"}, t));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "x_m,y_m,z_m,a_thickness_mm,b_thickness_mm");
  size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, t.common.size());

  // With a TLS, every map's offset on the same planes (|offset| of a map on the TLS: 0).
  const PlaneTable u = MeasurePlanes({&full}, reference, reference, o);
  ASSERT_EQ(u.offset.size(), 1u);
  ASSERT_EQ(u.common_offset_abs[0].size(), u.common.size());
  for (double v : u.common_offset_abs[0]) EXPECT_LT(v, 1e-12);
}

TEST(EveryKth, KeepsAtMostMaxPointsAtARegularStride) {
  Points p;
  for (int i = 0; i < 10; ++i) p.push_back({double(i), 0, 0});
  size_t stride = 0;
  EXPECT_EQ(EveryKth(p, 0, &stride).size(), 10u);
  EXPECT_EQ(stride, 1u);
  const Points four = EveryKth(p, 4, &stride);
  EXPECT_EQ(stride, 3u);  // ceil(10 / 4)
  ASSERT_EQ(four.size(), 4u);
  EXPECT_EQ(four[1].x(), 3.0);
  EXPECT_EQ(four[3].x(), 9.0);
  EXPECT_EQ(EveryKth(p, 100, &stride).size(), 10u);
  EXPECT_EQ(stride, 1u);
}

}  // namespace
}  // namespace hm::metrics
