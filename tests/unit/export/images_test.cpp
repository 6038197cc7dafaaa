// Bracket fusion: the radiometric merge recovers the reference exposure's tones with less
// noise than the reference image alone; Mertens keeps the size; bad brackets are rejected.
#include "stages/export/images.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hm::exporter {
namespace {

// A 1×n "image" of an irradiance ramp over 3 decades, exposed at t with noise, clipped, 8 bit.
RgbImage Expose(const std::vector<double>& E, double t, double gamma, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, 1.5 / 255.0);
  RgbImage im{1, static_cast<int>(E.size()), std::vector<uint8_t>(E.size() * 3)};
  for (size_t i = 0; i < E.size(); ++i) {
    const double lin = std::clamp(E[i] * t + noise(*rng), 0.0, 1.0);
    for (int c = 0; c < 3; ++c) {
      im.rgb[3 * i + c] = static_cast<uint8_t>(std::lround(255 * std::pow(lin, 1 / gamma)));
    }
  }
  return im;
}

TEST(Bracket, RadiometricMergeBeatsTheMiddleExposureAlone) {
  const double gamma = 2.2, t_ref = 4000;
  std::vector<double> E;
  for (int i = 0; i < 2000; ++i) E.push_back(std::pow(10.0, -3.0 + 3.0 * i / 1999.0) / t_ref);
  std::mt19937 rng(7);
  const std::vector<double> t = {1000, 4000, 16000};
  std::vector<RgbImage> bracket;
  for (double x : t) bracket.push_back(Expose(E, x, gamma, &rng));
  const RgbImage merged = MergeRadiometric(bracket, t, gamma, t_ref);
  // Error in linear units against the noiseless reference exposure, where it is not clipped.
  double err_merged = 0, err_middle = 0;
  int n = 0;
  for (size_t i = 0; i < E.size(); ++i) {
    const double truth = E[i] * t_ref;
    if (truth >= 0.98) continue;
    auto lin = [&](uint8_t dn) { return std::pow(dn / 255.0, gamma); };
    err_merged += std::pow(lin(merged.rgb[3 * i]) - truth, 2);
    err_middle += std::pow(lin(bracket[1].rgb[3 * i]) - truth, 2);
    ++n;
  }
  ASSERT_GT(n, 1000);
  EXPECT_LT(err_merged, 0.8 * err_middle);
  // Values clipped in every image stay clipped (no wrap-around).
  std::vector<RgbImage> white(3, RgbImage{1, 1, {255, 255, 255}});
  EXPECT_EQ(MergeRadiometric(white, t, gamma, t_ref).rgb[0], 255);
}

TEST(Bracket, MertensKeepsTheSizeAndBadBracketsFail) {
  std::mt19937 rng(3);
  const std::vector<double> E(64, 1e-4);
  std::vector<RgbImage> b = {Expose(E, 1000, 2.2, &rng), Expose(E, 4000, 2.2, &rng)};
  b[0].rows = b[1].rows = 8;
  b[0].cols = b[1].cols = 8;
  const RgbImage f = FuseExposures(b);
  EXPECT_EQ(f.rows, 8);
  EXPECT_EQ(f.rgb.size(), 8u * 8 * 3);
  EXPECT_THROW(FuseExposures({}), std::invalid_argument);
  EXPECT_THROW(MergeRadiometric(b, {1000}, 2.2, 1000), std::invalid_argument);
  EXPECT_THROW(MergeRadiometric(b, {1000, 0}, 2.2, 1000), std::invalid_argument);
  b[1].cols = 4;
  EXPECT_THROW(MergeRadiometric(b, {1000, 2000}, 2.2, 1000), std::invalid_argument);
}

}  // namespace
}  // namespace hm::exporter
