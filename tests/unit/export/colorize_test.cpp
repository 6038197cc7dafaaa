// Colourization against an analytic scene (tests/support/ring_scene.h): colour accuracy in
// CIE76 ΔE against the true albedo, the depth test against an occluder, the blend's
// preference for well-resolved views, and bad input.
#include "stages/export/colorize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stages/common/camera_model.h"
#include "stages/common/options.h"
#include "stages/export/export.h"
#include "tests/support/ring_scene.h"

namespace hm::exporter {
namespace {

using test::RingScene;
using test::SceneBox;

// The defaults of configs/defaults.yaml (the only place they live).
ColorizeOptions Defaults() { return DefaultOptions<ExportOptions>("export").color; }

RingScene Room() {
  RingScene s;
  s.room = {{-4, -3, 0}, {4, 3, 3}, {0.75, 0.55, 0.35}, true};
  s.solids.push_back({{1.5, 0.8, 0}, {2.5, 1.8, 1.0}, {0.15, 0.6, 0.25}, false});   // cabinet
  s.solids.push_back({{-1.2, -0.1, 0}, {-1.0, 0.1, 3}, {0.8, 0.08, 0.08}, false});  // red pillar
  return s;
}

struct Fixture {
  RingScene scene = Room();
  formats::Calibration cal;
  std::vector<Eigen::Vector3d> cams, points;
  std::vector<std::vector<uint8_t>> images;
};

Fixture Make(const std::vector<Eigen::Vector3d>& cams, const std::vector<Eigen::Vector3d>& lidars,
             int rows) {
  Fixture f;
  f.cal = test::SmallRingCalibration(rows, rows * 1224 / 1024);
  f.cams = cams;
  for (const auto& c : cams) {
    f.images.push_back(
        test::RenderRing(f.scene, f.cal, Eigen::Isometry3d(Eigen::Translation3d(c))));
  }
  for (const auto& l : lidars) {
    auto p = test::ScanScene(f.scene, l, 0.4, -60, 80);
    f.points.insert(f.points.end(), p.begin(), p.end());
  }
  return f;
}

ColorView ViewAt(const Eigen::Vector3d& pos) {
  ColorView v;
  v.camera_from_map = Eigen::Translation3d(-pos);
  v.t_min = -1;
  v.t_max = 1;
  return v;
}

RgbImage Image(const Fixture& f, size_t i) {
  return RgbImage{f.cal.image.rows, f.cal.image.cols, f.images[i]};
}

ColorizeResult RunAll(const Fixture& f, const ColorizeOptions& o) {
  const std::vector<double> time(f.points.size(), 0.0);
  Colorizer c(f.points, time, f.cal, o);
  for (size_t i = 0; i < f.cams.size(); ++i) c.AddView(ViewAt(f.cams[i]), Image(f, i));
  return c.Finish();
}

// Truly visible: some camera sees the point directly, inside its ring (3 px from the edges).
bool TrulyVisible(const Fixture& f, const Eigen::Vector3d& p) {
  RingCamera cam(f.cal.intrinsics);
  for (const auto& c : f.cams) {
    Eigen::Vector2d uv;
    if (!cam.Project(p - c, &uv)) continue;
    const double rho = std::hypot(uv[0] - f.cal.intrinsics.u0, uv[1] - f.cal.intrinsics.v0);
    if (rho < f.cal.image.ring_min_px + 3 || rho > f.cal.image.ring_max_px - 3) continue;
    if ((p - c).norm() < 15 && f.scene.Visible(c, p)) return true;
  }
  return false;
}

// The acceptance figure: of the points some camera truly sees, the share that is coloured
// within CIE76 ΔE 10 of the true albedo (both in L*a*b*, D65; the pixel decoded with the
// rendering's gamma). Uncoloured visible points count as misses.
TEST(Colorize, NinetyFivePercentOfVisiblePointsWithinDeltaE10) {
  const std::vector<Eigen::Vector3d> cams = {
      {-2.5, -1.5, 1.2}, {2.5, -1.5, 1.2}, {0.0, 1.8, 1.2}, {-2.8, 1.8, 1.2}};
  const Fixture f = Make(cams, cams, 1024);
  const ColorizeResult r = RunAll(f, Defaults());
  size_t visible = 0, good = 0, colored_hidden = 0, uncolored = 0;
  for (size_t i = 0; i < f.points.size(); ++i) {
    const Eigen::Vector3d& p = f.points[i];
    if (!TrulyVisible(f, p)) {
      colored_hidden += r.colored[i];
      continue;
    }
    ++visible;
    if (!r.colored[i]) {
      ++uncolored;
      continue;
    }
    const Eigen::Vector3d truth = test::LabFromLinear(f.scene.Albedo(f.scene.SurfaceOf(p), p));
    const double de = (test::LabFrom8Bit(&r.rgb[3 * i], f.scene.gamma) - truth).norm();
    good += de <= 10.0;
  }
  ASSERT_GT(visible, 20000u);
  const double share = double(good) / double(visible);
  RecordProperty("share_within_de10", std::to_string(share));
  std::printf("visible %zu, within dE 10: %.2f %%, uncoloured %zu; coloured though hidden %zu\n",
              visible, 100 * share, uncolored, colored_hidden);
  EXPECT_GE(share, 0.95);
}

// One camera, a red pillar between it and the wall, a second LiDAR position that scans the
// wall behind the pillar: none of those hidden wall points may take the pillar's red.
TEST(Colorize, HiddenPointsNeverTakeTheOccludersColour) {
  const Eigen::Vector3d cam(-2.0, 0.0, 1.2);
  const Fixture f = Make({cam}, {cam, Eigen::Vector3d(-2.5, 2.0, 1.2)}, 1024);
  const Eigen::Vector3d red = test::LabFromLinear(f.scene.solids[1].albedo);
  auto count = [&](const ColorizeResult& r, size_t* hidden_wall) {
    size_t red_hidden = 0;
    *hidden_wall = 0;
    for (size_t i = 0; i < f.points.size(); ++i) {
      const Eigen::Vector3d& p = f.points[i];
      // Room points in the pillar's shadow: the camera's ray towards them hits the pillar.
      double dist = 0;
      int id = 0;
      if (f.scene.SurfaceOf(p) != -1 || !f.scene.Cast(cam, p - cam, &dist, &id) || id != 1 ||
          dist > (p - cam).norm() - 0.05) {
        continue;
      }
      ++*hidden_wall;
      if (r.colored[i] && (test::LabFrom8Bit(&r.rgb[3 * i], 2.2) - red).norm() < 25) ++red_hidden;
    }
    return red_hidden;
  };
  size_t hidden_wall = 0;
  EXPECT_EQ(count(RunAll(f, Defaults()), &hidden_wall), 0u);
  ASSERT_GT(hidden_wall, 200u) << "the fixture must put wall points in the pillar's shadow";
  // The control: without a depth test most of them do take the red (the test can fail).
  ColorizeOptions off = Defaults();
  off.depth_tolerance_m = 10;
  const size_t red_without = count(RunAll(f, off), &hidden_wall);
  EXPECT_GT(red_without, hidden_wall / 2);
}

// With blend_views 1, a point seen from near and far takes the near view's sample.
TEST(Colorize, BestResolvedViewWins) {
  RingScene s;
  s.room = {{-6, -3, 0}, {6, 3, 3}, {0.5, 0.5, 0.5}, false};
  formats::Calibration cal = test::SmallRingCalibration(256, 306);
  const std::vector<Eigen::Vector3d> pts = {{6, 0, 1.2}};
  const std::vector<double> time = {0};
  ColorizeOptions o = Defaults();
  o.blend_views = 1;
  Colorizer c(pts, time, cal, o);
  RgbImage far{256, 306, std::vector<uint8_t>(256 * 306 * 3, 40)};
  RgbImage near{256, 306, std::vector<uint8_t>(256 * 306 * 3, 200)};
  EXPECT_EQ(c.AddView(ViewAt({-5, 0, 1.2}), far), 1u);
  EXPECT_EQ(c.AddView(ViewAt({4, 0, 1.2}), near), 1u);
  EXPECT_EQ(c.AddView(ViewAt({-4, 0, 1.2}), far), 1u);
  const ColorizeResult r = c.Finish();
  ASSERT_EQ(r.colored[0], 1);
  EXPECT_EQ(r.rgb[0], 200);
}

// A wall of map points 3 m in front of the camera and, 1.5 m in front, either one lone point
// (a LiDAR mixed-pixel return hanging in the air) or a small patch of 9 (a real object).
size_t HiddenBehind(bool patch) {
  const formats::Calibration cal = test::SmallRingCalibration(256, 306);
  std::vector<Eigen::Vector3d> pts;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) pts.emplace_back(3.0, 0.05 * i, 0.05 * j);
  }
  const int half = patch ? 1 : 0;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) pts.emplace_back(1.5, 0.02 * i, 0.02 * j);
  }
  const std::vector<double> time(pts.size(), 0.0);
  Colorizer c(pts, time, cal, Defaults());
  c.AddView(ViewAt({0, 0, 0}), RgbImage{256, 306, std::vector<uint8_t>(256 * 306 * 3, 90)});
  const ColorizeResult r = c.Finish();
  EXPECT_EQ(r.isolated_points, patch ? 0u : 1u);
  return r.hidden_samples;
}

TEST(Colorize, LoneMixedReturnsDoNotOccludeButObjectsDo) {
  EXPECT_EQ(HiddenBehind(false), 0u);
  EXPECT_GT(HiddenBehind(true), 4u);  // the control: the same place, with support, hides
}

// Samples that disagree with the best-resolved one (an edge, a silhouette) stay out of the
// blend; samples that agree within noise are averaged.
TEST(Colorize, BlendLeavesOutSamplesThatShowSomethingElse) {
  RingScene s;
  formats::Calibration cal = test::SmallRingCalibration(256, 306);
  const std::vector<Eigen::Vector3d> pts = {{6, 0, 1.2}};
  const std::vector<double> time = {0};
  ColorizeOptions o = Defaults();
  o.blend_views = 3;
  auto image = [](uint8_t v) { return RgbImage{256, 306, std::vector<uint8_t>(256 * 306 * 3, v)}; };
  Colorizer c(pts, time, cal, o);
  c.AddView(ViewAt({4, 0, 1.2}), image(200));   // nearest: best resolved
  c.AddView(ViewAt({-5, 0, 1.2}), image(40));   // far, something else
  c.AddView(ViewAt({-4, 0, 1.2}), image(190));  // far, agrees
  const ColorizeResult r = c.Finish();
  ASSERT_EQ(r.colored[0], 1);
  EXPECT_EQ(r.views[0], 2);
  EXPECT_GT(r.rgb[0], 190);
  EXPECT_LT(r.rgb[0], 200);
}

// A view whose time window holds no point's time would sample nothing: the stage skips it
// (and its images) on HasPointsInWindow's word, so that must never say false for a view that
// has points, and it says false for windows before, between and after the points' times.
TEST(Colorize, ViewsWithoutPointsInTheirWindowAreKnownBeforehand) {
  const formats::Calibration cal = test::SmallRingCalibration(128, 153);
  const std::vector<Eigen::Vector3d> pts = {{3, 0, 0}, {3, 0.1, 0}, {3, 0.2, 0}};
  const std::vector<double> time = {1000.2, 1001.7, 1250.0};
  Colorizer c(pts, time, cal, Defaults());
  auto window = [](double a, double b) {
    ColorView v = ViewAt({0, 0, 0});
    v.t_min = a;
    v.t_max = b;
    return v;
  };
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(c.HasPointsInWindow(window(-inf, inf)));
  EXPECT_TRUE(c.HasPointsInWindow(window(1001.5, 1001.8)));
  EXPECT_TRUE(c.HasPointsInWindow(window(1240, 1260)));
  EXPECT_TRUE(c.HasPointsInWindow(window(1250, 1250)));
  EXPECT_FALSE(c.HasPointsInWindow(window(900, 990)));    // before
  EXPECT_FALSE(c.HasPointsInWindow(window(1100, 1200)));  // between
  EXPECT_FALSE(c.HasPointsInWindow(window(1260, inf)));   // after
  EXPECT_FALSE(c.HasPointsInWindow(window(5, 4)));        // empty
  // Every point's own instant is inside: a true answer for each.
  for (double t : time) EXPECT_TRUE(c.HasPointsInWindow(window(t, t))) << t;
  // A point without a finite time passes AddView's window test for any view: none is skipped.
  const std::vector<double> with_nan = {1000.2, std::nan(""), 1250.0};
  Colorizer d(pts, with_nan, cal, Defaults());
  EXPECT_TRUE(d.HasPointsInWindow(window(1100, 1200)));
}

TEST(Colorize, UnseenPointsAreFlaggedAndBadInputRejected) {
  formats::Calibration cal = test::SmallRingCalibration(128, 153);
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 5}, {3, 0, 0}};  // above: outside the ring
  const std::vector<double> time = {0, 5};                          // second: outside window
  Colorizer c(pts, time, cal, Defaults());
  RgbImage im{128, 153, std::vector<uint8_t>(128 * 153 * 3, 90)};
  EXPECT_EQ(c.AddView(ViewAt({0, 0, 0}), im), 0u);
  const ColorizeResult r = c.Finish();
  EXPECT_EQ(r.colored_count, 0u);
  EXPECT_EQ(r.colored[0] + r.colored[1], 0);
  RgbImage wrong{64, 64, std::vector<uint8_t>(64 * 64 * 3, 0)};
  EXPECT_THROW(c.AddView(ViewAt({0, 0, 0}), wrong), std::invalid_argument);
  EXPECT_THROW(Colorizer(pts, {0.0}, cal, Defaults()), std::invalid_argument);
  ColorizeOptions bad = Defaults();
  bad.max_range_m = bad.min_range_m;
  EXPECT_THROW(Colorizer(pts, time, cal, bad), std::invalid_argument);
}

}  // namespace
}  // namespace hm::exporter
