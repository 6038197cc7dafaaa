// The solve on a synthetic scene with exact edges: from a guess off by 1.5°, 3 cm and 4 px it
// must recover the truth within the acceptance tolerances of issue 4.
#include "stages/calibrate/solver.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "formats/yaml_util.h"
#include "stages/calibrate/calibrate.h"
#include "stages/common/geometry.h"
#include "stages/common/options.h"
#include "tests/unit/calibrate/synthetic.h"

namespace hm::calibrate {
namespace {

// The solve's options of configs/defaults.yaml (bandwidths and bound_a given at 2048 rows;
// Solve scales them to the image, as in the stage).
SolveOptions Defaults() { return DefaultOptions<CalibrateOptions>("calibrate").solve; }

formats::Calibration Perturbed(const formats::Calibration& truth) {
  formats::Calibration g = truth;
  Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
  const double deg = M_PI / 180;
  d.linear() = formats::RotationFromRxRyRz(1.5 * deg, -1.2 * deg, 1.0 * deg);
  d.translation() = Eigen::Vector3d(0.03, -0.025, 0.02);
  g.camera_from_lidar = d * truth.camera_from_lidar;
  g.intrinsics.u0 -= 4;
  g.intrinsics.v0 += 3.5;
  g.intrinsics.c = 1, g.intrinsics.d = 0, g.intrinsics.e = 0;
  g.intrinsics.a.resize(5, 0.0);
  return g;
}

TEST(Solve, RecoversTruthOnSyntheticEdges) {
  const test::Synthetic s = test::MakeSynthetic(1024, 11, 0.002);
  const formats::Calibration guess = Perturbed(s.truth);
  const SolveResult r = Solve(EdgeSetFromImage(s.camera_edges), s.points, guess, Defaults());
  ASSERT_EQ(r.rounds.size(), 5u);
  // Compared in the canonical gauge (the image rotation of the affine moved into R).
  const formats::Calibration est = CanonicalGauge(r.calibration), tru = CanonicalGauge(s.truth);
  const double rot = RotationAngle(est.camera_from_lidar, tru.camera_from_lidar);
  const double tr = TranslationDistance(r.calibration.camera_from_lidar, s.truth.camera_from_lidar);
  EXPECT_LT(rot * 180 / M_PI, 0.1);
  EXPECT_LT(tr, 0.01);
  EXPECT_LT(IntrinsicsDifferencePx(tru, est.intrinsics, 2), 1.0);
  EXPECT_LT(IntrinsicsDifferencePx(s.truth, r.calibration.intrinsics, 2), 1.0);
  EXPECT_LT(r.projection_error_px, 1.0);
  EXPECT_GT(r.initial_projection_error_px, 3 * r.projection_error_px);
}

// Normals of a 1-px edge image from the local direction of its pixel chains (a PCA of the edge
// pixels within 3 px): the synthetic scene has no grey image to take a gradient of.
EdgeSet WithChainNormals(const Image8& edges) {
  EdgeSet e = EdgeSetFromImage(edges);
  for (const auto& q : e.q) {
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    int n = 0;
    for (int du = -3; du <= 3; ++du) {
      for (int dv = -3; dv <= 3; ++dv) {
        const int u = int(q[0]) + du, v = int(q[1]) + dv;
        if (u < 0 || v < 0 || u >= edges.rows || v >= edges.cols) continue;
        if (!edges.data[size_t(u) * edges.cols + v]) continue;
        const Eigen::Vector2d d(du, dv);
        C += d * d.transpose();
        ++n;
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    e.n.push_back(n >= 3 ? Eigen::Vector2d(es.eigenvectors().col(0)) : Eigen::Vector2d::Zero());
  }
  return e;
}

TEST(Solve, PointToEdgeRefinementKeepsTheTruthOnSyntheticEdges) {
  const test::Synthetic s = test::MakeSynthetic(1024, 11, 0.002);
  const formats::Calibration guess = Perturbed(s.truth);
  const SolveOptions o = Defaults();
  ASSERT_GT(o.refine_iterations, 0);
  const SolveResult r = Solve(WithChainNormals(s.camera_edges), s.points, guess, o);
  ASSERT_GT(r.rounds.size(), 5u);
  EXPECT_EQ(r.rounds.back().bandwidth_px, 0.0);  // the refinement ran
  const formats::Calibration est = CanonicalGauge(r.calibration), tru = CanonicalGauge(s.truth);
  EXPECT_LT(RotationAngle(est.camera_from_lidar, tru.camera_from_lidar) * 180 / M_PI, 0.1);
  EXPECT_LT(TranslationDistance(r.calibration.camera_from_lidar, s.truth.camera_from_lidar), 0.01);
  EXPECT_LT(IntrinsicsDifferencePx(s.truth, r.calibration.intrinsics, 2), 1.0);
  EXPECT_LT(r.projection_error_px, 1.0);
}

// Three gimbal states (pitch 0, 60 and 120 degrees about the LiDAR's y axis through a pivot
// beside it) seen jointly: each view's points go through its own lidar_from_ref. A transform
// applied the wrong way round (ref_from_lidar) leaves the pitched views 18-22 px off.
TEST(Solve, JointViewsOfSeveralGimbalStatesRecoverTheTruth) {
  const test::Synthetic s = test::MakeSynthetic(512, 14, 0.002);
  const formats::Calibration guess = Perturbed(s.truth);
  std::vector<EdgeSet> edges;
  std::vector<Eigen::Isometry3d> lidar_from_ref;
  for (double pitch_deg : {0.0, 60.0, 120.0}) {
    Eigen::Isometry3d ref_from_state = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d pivot(-0.03, 0, -0.05);  // pitch axis beside the LiDAR origin
    ref_from_state.linear() =
        Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    ref_from_state.translation() = pivot - ref_from_state.linear() * pivot;
    lidar_from_ref.push_back(ref_from_state.inverse());
    edges.push_back(EdgeSetFromImage(test::RenderView(s, lidar_from_ref.back())));
  }
  std::vector<View> views;
  for (size_t k = 0; k < edges.size(); ++k) views.push_back({&edges[k], lidar_from_ref[k]});
  const SolveResult r = Solve(views, s.points, guess, Defaults());
  ASSERT_EQ(r.view_projection_error_px.size(), 3u);
  const formats::Calibration est = CanonicalGauge(r.calibration), tru = CanonicalGauge(s.truth);
  EXPECT_LT(RotationAngle(est.camera_from_lidar, tru.camera_from_lidar) * 180 / M_PI, 0.1);
  EXPECT_LT(TranslationDistance(r.calibration.camera_from_lidar, s.truth.camera_from_lidar), 0.01);
  EXPECT_LT(IntrinsicsDifferencePx(s.truth, r.calibration.intrinsics, 2), 1.0);
  for (double e : r.view_projection_error_px) EXPECT_LT(e, 1.0);
  EXPECT_GT(r.initial_projection_error_px, 3 * r.projection_error_px);
}

// A wall 3 m ahead and a 40 cm panel 1.5 m ahead; the camera 20 cm to the LiDAR's right.
TEST(Visibility, HidesWhatANearerSurfaceCoversFromTheCameraNotFromTheLidar) {
  std::vector<Eigen::Vector3f> cloud;
  for (double y = -2; y <= 2; y += 0.01) {
    for (double z = -1; z <= 1; z += 0.01) cloud.emplace_back(3.f, float(y), float(z));
  }
  for (double y = -0.2; y <= 0.2; y += 0.005) {
    for (double z = -0.5; z <= 0.5; z += 0.005) cloud.emplace_back(1.5f, float(y), float(z));
  }
  const std::vector<Eigen::Vector3d> points = {
      {3, 0, 0},     // behind the panel's middle from both: hidden
      {3, 1, 0},     // open wall: visible
      {1.5, 0, 0},   // on the panel: visible
      {3, 0.5, 0},   // the LiDAR sees it past the panel's edge, the camera looks through the panel
      {3, -0.5, 0},  // on the camera's side of the panel: visible to both
  };
  Eigen::Isometry3d camera_from_lidar = Eigen::Isometry3d::Identity();
  camera_from_lidar.translation() = Eigen::Vector3d(0, 0.2, 0);  // camera at y = −0.2 m
  const std::vector<char> vis = VisibleFromCamera(cloud, points, camera_from_lidar, 0.5, 0.05);
  ASSERT_EQ(vis.size(), points.size());
  EXPECT_FALSE(vis[0]);
  EXPECT_TRUE(vis[1]);
  EXPECT_TRUE(vis[2]);
  EXPECT_FALSE(vis[3]);
  EXPECT_TRUE(vis[4]);
  // Seen from the LiDAR itself the point past the panel's edge is visible.
  EXPECT_TRUE(VisibleFromCamera(cloud, points, Eigen::Isometry3d::Identity(), 0.5, 0.05)[3]);
  // No cloud or no cell size: no test, everything visible.
  for (char v : VisibleFromCamera({}, points, camera_from_lidar, 0.5, 0.05)) EXPECT_TRUE(v);
  for (char v : VisibleFromCamera(cloud, points, camera_from_lidar, 0, 0.05)) EXPECT_TRUE(v);
}

TEST(Solve, CostCurvesHaveTheirMinimumAtTheResult) {
  const test::Synthetic s = test::MakeSynthetic(512, 12, 0.0);
  const KdeGrid g = BuildKde(s.camera_edges, 4, Kernel::kGaussian, 0.25);
  const auto curves = CostCurves(g, s.points, s.truth, Defaults(), 21, 2, 0.05);
  ASSERT_EQ(curves.size(), 6u);
  for (const auto& c : curves) {
    const size_t best = size_t(std::min_element(c.costs.begin(), c.costs.end()) - c.costs.begin());
    EXPECT_NEAR(c.offsets[best], 0.0, c.unit == "deg" ? 0.21 : 0.006) << c.parameter;
  }
}

// Bandwidths and r(θ)'s bounds are given at bandwidth_reference_rows and follow the image; the
// bandwidths never drop below min_bandwidth_px; the centre's bound stays in pixels.
TEST(Solve, OptionsScaleToTheImageRows) {
  const SolveOptions o = Defaults();
  ASSERT_EQ(o.bandwidth_reference_rows, 2048);
  const SolveOptions s = ScaledToImage(o, 512);
  ASSERT_EQ(s.bandwidths_px.size(), o.bandwidths_px.size());
  for (size_t i = 0; i < s.bandwidths_px.size(); ++i) {
    EXPECT_EQ(s.bandwidths_px[i], std::max(o.min_bandwidth_px, o.bandwidths_px[i] / 4));
  }
  EXPECT_EQ(s.bandwidths_px.back(), o.min_bandwidth_px);  // 2 px / 4 is below the floor
  for (size_t i = 0; i < s.bound_a.size(); ++i) EXPECT_EQ(s.bound_a[i], o.bound_a[i] / 4);
  EXPECT_EQ(s.bound_centre_px, o.bound_centre_px);
  EXPECT_EQ(s.bandwidth_reference_rows, 0);
  // Scaled options are final: scaling them again changes nothing.
  EXPECT_EQ(ScaledToImage(s, 512).bandwidths_px, s.bandwidths_px);
  EXPECT_EQ(ScaledBandwidth(o, 32, 1024), 16);
}

TEST(Solve, FailsWhenNothingProjectsIntoTheRing) {
  const test::Synthetic s = test::MakeSynthetic(256, 13, 0.0);
  std::vector<Eigen::Vector3d> behind = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, -5)};
  formats::Calibration g = s.truth;
  g.intrinsics.a.resize(5, 0.0);
  EXPECT_THROW(Solve(EdgeSetFromImage(s.camera_edges), behind, g, Defaults()), std::runtime_error);
}

}  // namespace
}  // namespace hm::calibrate
