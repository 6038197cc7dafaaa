// Exposure fusion and Canny thresholds for colour, grey and 16-bit brackets (issue 28): a grey
// bracket fuses as one channel with a well-exposedness weight (not to its plain average), the
// thresholds follow the image's own gradients, and the two together find a low-contrast step
// that the fixed thresholds miss.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/common/camera_model.h"
#include "stages/common/options.h"

namespace hm::calibrate {
namespace {

// The fusion weights of configs/defaults.yaml.
FusionOptions Defaults() { return DefaultOptions<CalibrateOptions>("calibrate").fusion; }

// A ring image geometry around the centre of a rows × cols image.
formats::Calibration Ring(int rows, int cols) {
  formats::Calibration c;
  c.image.rows = rows;
  c.image.cols = cols;
  c.intrinsics.u0 = 0.5 * (rows - 1);
  c.intrinsics.v0 = 0.5 * (cols - 1);
  c.intrinsics.a = {0.0, 1.0};
  c.image.ring_min_px = 0.15 * rows;
  c.image.ring_max_px = 0.48 * rows;
  return c;
}

// Radiance: a wall of 0.30 with a poster of 0.36 on the right half (a weak step), and a bright
// lamp patch of 1.5 at the top; exposures ×¼, ×1, ×4, ×16 of an 8-bit sensor with gamma 2.2,
// noise 1 DN, clipping (the two longest saturate on the wall). `channels` 1 or 3 (three equal
// channels: a grey image saved as RGB).
std::vector<Frame> Bracket(int rows, int cols, int channels, int bits, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1.0);
  std::vector<Frame> b;
  for (double gain : {0.25, 1.0, 4.0, 16.0}) {
    Frame f;
    f.rows = rows, f.cols = cols, f.channels = channels, f.bits = bits;
    f.data.resize(size_t(rows) * cols * channels);
    for (int u = 0; u < rows; ++u) {
      for (int v = 0; v < cols; ++v) {
        const double radiance = u < rows / 8 ? 1.5 : (v > cols / 2 ? 0.36 : 0.30);
        const double lin = std::clamp(gain * radiance + noise(rng) / 255.0, 0.0, 1.0);
        const double code8 = 255.0 * std::pow(lin, 1 / 2.2);
        const double code = bits == 16 ? code8 * 257.0 : std::round(code8);
        for (int c = 0; c < channels; ++c) {
          f.data[(size_t(u) * cols + v) * channels + c] = uint16_t(std::lround(code));
        }
      }
    }
    b.push_back(f);
  }
  return b;
}

// Mean grey level of a column band of rows [u0, u1) of a fused image.
double Mean(const Image8& im, int u0, int u1, int v0, int v1) {
  double s = 0;
  int n = 0;
  for (int u = u0; u < u1; ++u) {
    for (int v = v0; v < v1; ++v) {
      s += im.data[(size_t(u) * im.cols + v) * im.channels];
      ++n;
    }
  }
  return s / n;
}

TEST(Fusion, GreyBracketsFuseAsOneChannelAndKeepTheWellExposedFrame) {
  const int rows = 96, cols = 112;
  const auto grey = Bracket(rows, cols, 1, 8, 1);
  const auto rgb = Bracket(rows, cols, 3, 8, 1);  // the same values in three channels
  EXPECT_TRUE(IsGreyFrame(grey[0]));
  EXPECT_TRUE(IsGreyFrame(rgb[0]));
  const FusionOptions o = Defaults();
  const Image8 a = FuseExposures(grey, o), b = FuseExposures(rgb, o);
  ASSERT_EQ(a.channels, 1);
  ASSERT_EQ(b.channels, 1);
  EXPECT_EQ(a.data, b.data);
  // The step between wall and poster is 161 - 148 = 13 DN in the ×1 frame, 7 DN in the ×¼ one
  // and 0 in the saturated ×4 and ×16. The old fusion (OpenCV's colour weights on the bracket
  // read as three equal channels) weighted every frame alike: its step was the mean of the
  // frames' steps, about 5 DN. Contrast alone (no well-exposedness) favours the noisy frames.
  auto step_of = [&](const Image8& im) {
    const int u0 = rows / 2 - 10, u1 = rows / 2 + 10;
    return Mean(im, u0, u1, cols / 2 + 4, cols / 2 + 14) -
           Mean(im, u0, u1, cols / 2 - 14, cols / 2 - 4);
  };
  double mean_step = 0;
  for (const Frame& f : grey) mean_step += step_of(FuseExposures({f}, o)) / double(grey.size());
  FusionOptions contrast_only = o;
  contrast_only.grey_exposure_weight = 0;
  const double step = step_of(a);
  std::printf("step: fused %.2f, contrast only %.2f, mean of the frames %.2f DN\n", step,
              step_of(FuseExposures(grey, contrast_only)), mean_step);
  EXPECT_LT(mean_step, 6.0);
  EXPECT_GT(step, 1.5 * mean_step);
  EXPECT_GT(step, step_of(FuseExposures(grey, contrast_only)));
}

TEST(Fusion, SixteenBitBracketsFuseLikeTheirEightBitValues) {
  const auto b8 = Bracket(64, 80, 1, 8, 2), b16 = Bracket(64, 80, 1, 16, 2);
  const Image8 a = FuseExposures(b8, Defaults()), b = FuseExposures(b16, Defaults());
  ASSERT_EQ(a.data.size(), b.data.size());
  // 16-bit keeps the fraction the 8-bit codes round away, which moves the contrast weights a
  // little: equal on average, a few DN at most.
  int worst = 0;
  double sum = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const int d = std::abs(int(a.data[i]) - int(b.data[i]));
    worst = std::max(worst, d);
    sum += d;
  }
  std::printf("16 vs 8 bit: mean %.2f, largest %d DN\n", sum / double(a.data.size()), worst);
  EXPECT_LE(sum / double(a.data.size()), 1.5);
  EXPECT_LE(worst, 6);
}

TEST(Fusion, ColourBracketsStayColourAndMismatchedBracketsThrow) {
  auto b = Bracket(32, 40, 3, 8, 3);
  b[1].data[4] += 7;  // one pixel with unequal channels: colour
  EXPECT_FALSE(IsGreyFrame(b[1]));
  EXPECT_EQ(FuseExposures(b, Defaults()).channels, 3);
  b[2].bits = 16;
  EXPECT_THROW(FuseExposures(b, Defaults()), std::invalid_argument);
  EXPECT_THROW(FuseExposures({}, Defaults()), std::invalid_argument);
}

// Fusing only the ring's square (the speed-up of issue 26): inside the ring the fused image
// stays within a few DN of the whole image's (the pyramid's coarsest levels differ), outside the
// square it is the middle frame, and without a ring the whole image is fused as before.
TEST(Fusion, RingSquareMatchesTheWholeImageInsideTheRing) {
  const int rows = 256, cols = 384;
  auto b = Bracket(rows, cols, 3, 8, 5);
  for (Frame& f : b) f.data[1] += 9;  // unequal channels: a colour bracket
  const FusionOptions whole_opt = Defaults();
  FusionOptions ring = whole_opt;
  ring.ring_u0 = 0.5 * (rows - 1);
  ring.ring_v0 = 0.5 * (cols - 1);
  ring.ring_radius_px = 0.3 * rows;
  const Image8 whole = FuseExposures(b, whole_opt), crop = FuseExposures(b, ring);
  ASSERT_EQ(crop.channels, 3);
  ASSERT_EQ(crop.channels, 3);
  ASSERT_EQ(crop.data.size(), whole.data.size());
  int worst = 0;
  size_t inside = 0;
  for (int u = 0; u < rows; ++u) {
    for (int v = 0; v < cols; ++v) {
      if (std::hypot(u - ring.ring_u0, v - ring.ring_v0) > ring.ring_radius_px) continue;
      ++inside;
      for (int c = 0; c < 3; ++c) {
        const size_t k = (size_t(u) * cols + v) * 3 + c;
        worst = std::max(worst, std::abs(int(crop.data[k]) - int(whole.data[k])));
      }
    }
  }
  ASSERT_GT(inside, 10000u);
  EXPECT_LE(worst, 6);
  // Column 0 lies outside the square (it spans v0 ± 0.3 rows + the margin): the middle frame.
  for (int u = 1; u < rows; u += 17) {
    const size_t k = size_t(u) * cols * 3;
    EXPECT_EQ(crop.data[k], b[b.size() / 2].data[k]) << "row " << u;
  }
  EXPECT_NE(crop.data, whole.data);  // the square was fused on its own
}

// A vertical step of `contrast` DN in a noisy grey image, the ring about the centre.
Image8 StepImage(int rows, int cols, double contrast, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1.0);
  Image8 im;
  im.rows = rows, im.cols = cols, im.channels = 1;
  im.data.resize(size_t(rows) * cols);
  for (int u = 0; u < rows; ++u) {
    for (int v = 0; v < cols; ++v) {
      const double x = 100 + (v > cols / 2 ? contrast : 0) + noise(rng);
      im.data[size_t(u) * cols + v] = uint8_t(std::clamp(std::lround(x), 0L, 255L));
    }
  }
  return im;
}

int EdgeCount(const Image8& e) { return int(std::count(e.data.begin(), e.data.end(), 255)); }

TEST(CannyThresholds, FollowTheImageAndFindAStepTheFixedOnesMiss) {
  const int rows = 128, cols = 150;
  const formats::Calibration ring = Ring(rows, cols);
  CameraEdgeOptions fixed{30, 90, 0, 4};
  CameraEdgeOptions adaptive = fixed;
  adaptive.thresholds = "gradient";
  adaptive.high_per_median = 3.56;
  adaptive.high_min = 12;
  adaptive.low_ratio = 1.0 / 3;
  // A 7 DN step (a Sobel magnitude of ~28): under the fixed high threshold of 90.
  const Image8 weak = StepImage(rows, cols, 7, 4);
  CannyThresholds t;
  const Image8 e_fixed = CameraEdges(weak, ring.image, ring.intrinsics, fixed, &t);
  EXPECT_FALSE(t.from_gradient);
  EXPECT_EQ(t.high, 90);
  EXPECT_EQ(EdgeCount(e_fixed), 0);
  const Image8 e_adapt = CameraEdges(weak, ring.image, ring.intrinsics, adaptive, &t);
  EXPECT_TRUE(t.from_gradient);
  EXPECT_GT(t.median, 0);
  EXPECT_NEAR(t.low, t.high / 3, 1e-9);
  EXPECT_LT(t.high, 28);  // below the step, above the noise
  // The step crosses the ring twice (about 2 × (ring_max − ring_min) rows); few noise edges.
  const double ring_rows = 2 * (ring.image.ring_max_px - ring.image.ring_min_px);
  EXPECT_GT(EdgeCount(e_adapt), 0.8 * ring_rows);
  EXPECT_LT(EdgeCount(e_adapt), 1.5 * ring_rows);
  // Doubling the noise raises the thresholds with it (the rule scales with the image).
  Image8 noisy = weak;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1.0);
  for (auto& x : noisy.data) x = uint8_t(std::clamp(std::lround(x + n(rng)), 0L, 255L));
  CannyThresholds t2;
  CameraEdges(noisy, ring.image, ring.intrinsics, adaptive, &t2);
  EXPECT_GT(t2.high, 1.2 * t.high);
}

}  // namespace
}  // namespace hm::calibrate
