// The shared ROI geometry: the point-in-polygon test and the ROI prism grown by a margin (the
// fine map's crop and metrics' coarse_roi crop), and the unit constants.
#include "stages/common/geometry.h"

#include <gtest/gtest.h>

#include "formats/session.h"

namespace hm {
namespace {

TEST(GeometryTest, InPolygonFollowsTheEvenOddRule) {
  // An L shape: the notch at the top right is outside.
  const std::vector<Eigen::Vector2d> l = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
  EXPECT_TRUE(InPolygon(l, {1, 1}));
  EXPECT_TRUE(InPolygon(l, {1, 3.9}));
  EXPECT_TRUE(InPolygon(l, {3.9, 1}));
  EXPECT_FALSE(InPolygon(l, {3, 3}));
  EXPECT_FALSE(InPolygon(l, {-0.1, 1}));
  EXPECT_FALSE(InPolygon(l, {5, 1}));
  EXPECT_FALSE(InPolygon({}, {0, 0}));
}

// The fine map's crop: the ROI polygon grown by a disk of the margin, the z range widened.
TEST(GeometryTest, RoiCropKeepsAMarginAroundThePolygon) {
  formats::Roi roi;
  roi.present = true;
  roi.polygon = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  roi.z_min = 0;
  roi.z_max = 3;
  const auto in = [&](double x, double y, double z, double m) {
    return InRoi(roi, Eigen::Vector3d(x, y, z), m);
  };
  EXPECT_TRUE(in(2, 1, 1, 0));
  EXPECT_FALSE(in(-0.05, 1, 1, 0));   // a wall's noise tail just behind the edge x = 0 ...
  EXPECT_TRUE(in(-0.05, 1, 1, 0.1));  // ... is kept with a margin
  EXPECT_FALSE(in(-0.15, 1, 1, 0.1));
  EXPECT_TRUE(in(4.07, 3.07, 1, 0.1));   // off the corner by 9.9 cm
  EXPECT_FALSE(in(4.08, 3.08, 1, 0.1));  // by 11.3 cm: the grown corner is round
  EXPECT_TRUE(in(2, 1, -0.08, 0.1));
  EXPECT_FALSE(in(2, 1, 3.12, 0.1));
  roi.present = false;
  EXPECT_TRUE(in(100, 100, 100, 0));
}

TEST(GeometryTest, UnitConstants) {
  EXPECT_DOUBLE_EQ(180 * kDeg, M_PI);
  EXPECT_DOUBLE_EQ(kStandardGravity, 9.80665);
}

}  // namespace
}  // namespace hm
