#include "stages/common/camera_model.h"

#include <gtest/gtest.h>

#include <random>

#include "stages/common/geometry.h"

namespace hm {
namespace {

formats::RingIntrinsics Seedlike() {
  // Roughly the seed rig: θ from ~55° to ~125° maps onto radii 250..1000 px.
  return {1024, 1224, 1.002, 0.001, -0.0007, {-900, 1000, 15, -3, 0.4}};
}

TEST(RingCamera, ProjectUnprojectRoundTrip) {
  RingCamera cam(Seedlike());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> th(1.0, 2.1), ph(-M_PI, M_PI), r(0.5, 30);
  for (int i = 0; i < 2000; ++i) {
    double t = th(rng), p = ph(rng), d = r(rng);
    Eigen::Vector3d P =
        d * Eigen::Vector3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project(P, &uv));
    Eigen::Vector3d ray;
    ASSERT_TRUE(cam.Unproject(uv, &ray));
    EXPECT_LT((ray - P.normalized()).norm(), 1e-9) << i;
  }
}

TEST(RingCamera, ModelMatchesTheFormula) {
  // (u, v) = [[c, d], [e, 1]] r(θ) (cos φ, sin φ) + (u0, v0), u the row.
  formats::RingIntrinsics k = Seedlike();
  RingCamera cam(k);
  const double theta = 1.3, phi = 0.7;
  Eigen::Vector3d P(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                    std::cos(theta));
  double r = 0;
  for (int i = 4; i >= 0; --i) r = r * theta + k.a[i];
  Eigen::Vector2d uv;
  cam.Project(P * 3.0, &uv);
  EXPECT_NEAR(uv[0], k.c * r * std::cos(phi) + k.d * r * std::sin(phi) + k.u0, 1e-9);
  EXPECT_NEAR(uv[1], k.e * r * std::cos(phi) + r * std::sin(phi) + k.v0, 1e-9);
}

TEST(RingCamera, InRingMask) {
  formats::ImageGeometry g{2048, 2448, 250, 1000};
  formats::RingIntrinsics k = Seedlike();
  EXPECT_TRUE(InRing(g, k, {1024 + 500, 1224}));
  EXPECT_FALSE(InRing(g, k, {1024 + 100, 1224}));
  EXPECT_FALSE(InRing(g, k, {1024, 1224 + 1100}));
}

TEST(Geometry, GimbalKinematicsAtZeroIsTheMountChain) {
  Isometry3d a = MakeIsometry({0, 0, 0.1}, {0, 0, 0.5});
  Isometry3d b = MakeIsometry({0.05, 0, 0}, {0.02, 0, 0.1});
  Isometry3d c = MakeIsometry({0, 0.02, 0}, {0, 0, 0.05});
  EXPECT_TRUE(BaseFromLidar(a, b, c, 0, 0).isApprox(a * b * c, 1e-12));
  Isometry3d t = BaseFromLidar(a, b, c, 0.3, -0.4);
  Isometry3d rz = MakeIsometry({0, 0, -0.4}, Eigen::Vector3d::Zero());
  Isometry3d ry = MakeIsometry({0, 0.3, 0}, Eigen::Vector3d::Zero());
  EXPECT_TRUE(t.isApprox(a * rz * b * ry * c, 1e-12));
  EXPECT_NEAR(RotationAngle(MakeIsometry({0, 0, 0.2}, {}), Isometry3d::Identity()), 0.2, 1e-12);
}

}  // namespace
}  // namespace hm
