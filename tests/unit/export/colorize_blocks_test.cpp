// The colourization's spatial blocks and polar-band mask (colorize_blocks.h): what lets a view
// skip points must never skip one the view could see.
#include "stages/export/colorize_blocks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "stages/common/camera_model.h"
#include "tests/support/ring_scene.h"

namespace hm::exporter {
namespace {

TEST(ColorizeBlocks, EveryFinitePointInOneBlockWithinItsSphere) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-7, 9);
  std::vector<Eigen::Vector3d> pts(20000);
  std::vector<double> time(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i] = {x(rng), x(rng), 0.2 * x(rng)};
    time[i] = double(i % 97);
  }
  pts[5].x() = std::numeric_limits<double>::quiet_NaN();
  time[7] = std::numeric_limits<double>::quiet_NaN();
  const PointBlocks b = MakeBlocks(pts, time, 0.5);
  ASSERT_EQ(b.order.size(), pts.size() - 1);  // the NaN point is in no block
  std::vector<int> seen(pts.size(), 0);
  size_t non_finite_blocks = 0;
  for (const PointBlocks::Block& blk : b.blocks) {
    ASSERT_LT(blk.begin, blk.end);
    non_finite_blocks += !blk.all_times_finite;
    for (uint32_t j = blk.begin; j < blk.end; ++j) {
      const size_t i = b.order[j];
      ++seen[i];
      const Eigen::Vector3d p = blk.centre + b.offset[j].cast<double>();
      EXPECT_LT((p - pts[i]).norm(), 1e-6);
      EXPECT_LE((pts[i] - blk.centre).norm(), blk.radius);
      EXPECT_LE(blk.radius, 0.5 * std::sqrt(3.0) + 1e-6);  // inside one 0.5 m cube
      if (std::isfinite(time[i])) {
        EXPECT_GE(time[i], blk.t_min);
        EXPECT_LE(time[i], blk.t_max);
      }
    }
  }
  EXPECT_EQ(non_finite_blocks, 1u);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(seen[i], i == 5 ? 0 : 1) << i;
}

TEST(ColorizeBlocks, ThetaMaskKeepsEveryDirectionTheRingSees) {
  const formats::Calibration cal = test::SmallRingCalibration(256, 306);
  const double lo = cal.image.ring_min_px, hi = cal.image.ring_max_px;
  const ThetaMask mask(cal.image, cal.intrinsics, lo, hi);
  RingCamera cam(cal.intrinsics);
  int in_ring = 0, refused = 0;
  for (int i = 0; i <= 1800; ++i) {
    const double theta = M_PI * i / 1800;
    for (int a = 0; a < 72; ++a) {
      const double phi = 2 * M_PI * a / 72;
      const Eigen::Vector3d ray(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(ray, &uv));
      const bool image =
          uv[0] >= 0 && uv[1] >= 0 && uv[0] <= cal.image.rows - 1 && uv[1] <= cal.image.cols - 1;
      const double rho = std::hypot(uv[0] - cal.intrinsics.u0, uv[1] - cal.intrinsics.v0);
      if (image) {
        EXPECT_TRUE(mask.MayBeInImage(theta, theta)) << theta;
      }
      if (image && rho >= lo && rho <= hi) {
        ++in_ring;
        EXPECT_TRUE(mask.MayBeInRing(theta, theta)) << theta;
      }
    }
    refused += !mask.MayBeInRing(theta, theta);
  }
  EXPECT_GT(in_ring, 1000);
  EXPECT_GT(refused, 100) << "the mask must refuse the polar caps the ring does not see";
}

}  // namespace
}  // namespace hm::exporter
