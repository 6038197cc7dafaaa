#include "stages/common/gicp.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "formats/ply.h"
#include "stages/common/geometry.h"
#include "stages/common/kdtree.h"
#include "tests/support/gicp_fixtures.h"

namespace hm {
namespace {

using test::GicpTestOptions;
using test::kPi;
using test::PoseYpr;

const std::string kPairDir = std::string(HM_TEST_DATA_DIR) + "/small_gicp_pair/";

// Two station scans of the synthetic room 3.6 m apart, 35° of yaw and a little tilt between
// them, with the Mid-360's 2 cm (1σ) range noise; both downsampled to 10 cm voxels.
struct StationPair {
  std::vector<Eigen::Vector3d> target, source;
  Eigen::Isometry3d truth;  // target_from_source
};

StationPair MakeStationPair(double range_sigma_m) {
  const auto scene = test::SyntheticRoom();
  const Eigen::Isometry3d world_from_a = PoseYpr(-2.0, -1.0, 1.2, 0.0, 1.0, -0.5);
  const Eigen::Isometry3d world_from_b = PoseYpr(1.5, 0.2, 1.3, 35.0, -2.0, 1.5);
  StationPair p;
  p.target = VoxelDownsample(
      test::SimulateStationScan(scene, world_from_a, 120000, range_sigma_m, 1), 0.1);
  p.source = VoxelDownsample(
      test::SimulateStationScan(scene, world_from_b, 120000, range_sigma_m, 2), 0.1);
  p.truth = world_from_a.inverse() * world_from_b;
  return p;
}

// The fine stage starts from gimbal/station priors off by up to 20 cm / 3° (issue 6).
Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& T) {
  return T * MakeIsometry(Eigen::Vector3d(1.0, -2.0, 2.0).normalized() * 3.0 * kDeg,
                          Eigen::Vector3d(0.12, -0.1, 0.12));
}

GicpResult AlignPoints(const std::vector<Eigen::Vector3d>& target,
                       const std::vector<Eigen::Vector3d>& source, const Eigen::Isometry3d& init,
                       const GicpOptions& o) {
  return AlignGicp(GicpCloud(target, o), GicpCloud(source, o), init, o);
}

TEST(GicpOptions, TestOptionsPassAndZeroedStructFails) {
  std::string why;
  EXPECT_TRUE(GicpTestOptions().Check(&why)) << why;
  GicpOptions zero{};
  EXPECT_FALSE(zero.Check(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos) << why;

  GicpOptions o = GicpTestOptions();
  o.num_neighbors = 2;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("num_neighbors"), std::string::npos);
  o = GicpTestOptions();
  o.robust_kernel = RobustKernel::kHuber;  // width 0 is only fine without a kernel
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("robust_kernel_width_m"), std::string::npos);
  o.num_threads = 0;
  EXPECT_THROW(GicpCloud({{0, 0, 0}}, o), std::invalid_argument);
}

TEST(GicpCloud, TooFewOrNonFinitePointsThrow) {
  const GicpOptions o = GicpTestOptions();
  std::vector<Eigen::Vector3d> pts(static_cast<size_t>(o.num_neighbors - 1),
                                   Eigen::Vector3d::Zero());
  EXPECT_THROW(GicpCloud(pts, o), std::invalid_argument);
  for (size_t i = 0; i < 100; ++i) pts.emplace_back(0.1 * i, 0.01 * i * i, 0.0);
  EXPECT_NO_THROW(GicpCloud(pts, o));
  pts[50].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    GicpCloud c(pts, o);
    ADD_FAILURE() << "a NaN point was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 50"), std::string::npos) << e.what();
  }
}

TEST(GicpCloud, InputIndexMapsBack) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Eigen::Vector3d> pts(700);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const GicpCloud c(pts, GicpTestOptions());
  ASSERT_EQ(c.size(), pts.size());
  std::vector<int> seen(pts.size(), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    const int src = c.input_index()[i];
    EXPECT_EQ(c.points()[i], pts[static_cast<size_t>(src)]);
    ++seen[static_cast<size_t>(src)];
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(pts.size()));
}

TEST(GicpCloud, NeighbourGraphKeepsNearestExact) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::vector<Eigen::Vector3d> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng));
  const GicpCloud cloud(pts, GicpTestOptions());
  const KdTree3d& tree = cloud.tree();
  for (int trial = 0; trial < 400; ++trial) {
    const size_t near = static_cast<size_t>(trial * 7) % tree.size();
    // Queries just off a point (the walk certifies) and anywhere (it often cannot).
    const Eigen::Vector3d q =
        trial % 2 == 0 ? tree.points()[near] + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng))
                       : Eigen::Vector3d(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : tree.points()) best = std::min(best, (p - q).squaredNorm());
    for (const int hint : {static_cast<int>(near), static_cast<int>((near + 1500) % tree.size())}) {
      int idx = -1;
      double sq = 0.0;
      ASSERT_TRUE(tree.Nearest(q, 1e9, hint, &idx, &sq));
      EXPECT_EQ(sq, best) << "trial " << trial << " hint " << hint;
      EXPECT_EQ((tree.points()[static_cast<size_t>(idx)] - q).squaredNorm(), best);
      EXPECT_FALSE(tree.Nearest(q, best * 0.999, hint, &idx, &sq));
    }
  }
}

// The leaf-batched neighbour search must find each point's true k nearest: the normals equal
// those of a brute-force k-neighbourhood (random points, so no ties at the k-th distance).
TEST(GicpCloud, NormalsMatchBruteForceNeighbourhoods) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Eigen::Vector3d> pts(1500);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng) + 0.2 * p.x());
  const GicpOptions o = GicpTestOptions();
  const GicpCloud cloud(pts, o);
  const auto& cp = cloud.points();
  std::vector<std::pair<double, size_t>> d(cp.size());
  for (size_t i = 0; i < cp.size(); ++i) {
    for (size_t j = 0; j < cp.size(); ++j) d[j] = {(cp[j] - cp[i]).squaredNorm(), j};
    std::nth_element(d.begin(), d.begin() + (o.num_neighbors - 1), d.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < o.num_neighbors; ++j) mean += cp[d[static_cast<size_t>(j)].second];
    mean /= o.num_neighbors;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < o.num_neighbors; ++j) {
      const Eigen::Vector3d e = cp[d[static_cast<size_t>(j)].second] - mean;
      cov += e * e.transpose();
    }
    const Eigen::Vector3d n =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    ASSERT_NEAR(std::abs(n.dot(cloud.normals()[i])), 1.0, 1e-9) << "point " << i;
    const Eigen::Matrix3d reg =
        Eigen::Matrix3d::Identity() - (1.0 - o.covariance_epsilon) * n * n.transpose();
    ASSERT_TRUE(cloud.covariances()[i].isApprox(reg, 1e-9)) << "point " << i;
  }
}

TEST(VoxelDownsample, AveragesEachVoxel) {
  const std::vector<Eigen::Vector3d> pts = {
      {0.1, 0.1, 0.1}, {0.3, 0.3, 0.3}, {1.5, 0.2, 0.2}, {-0.2, 0.1, 0.1}};
  const auto out = VoxelDownsample(pts, 1.0);
  ASSERT_EQ(out.size(), 3u);
  // Sorted by voxel key: x = −1, then 0, then 1.
  EXPECT_TRUE(out[0].isApprox(Eigen::Vector3d(-0.2, 0.1, 0.1)));
  EXPECT_TRUE(out[1].isApprox(Eigen::Vector3d(0.2, 0.2, 0.2)));
  EXPECT_TRUE(out[2].isApprox(Eigen::Vector3d(1.5, 0.2, 0.2)));
  EXPECT_THROW(VoxelDownsample(pts, 0.0), std::invalid_argument);
  EXPECT_THROW(VoxelDownsample({{1e9, 0, 0}}, 0.01), std::invalid_argument);
}

// A noisy horizontal plane (1 cm noise) a quarter of a 3 cm voxel above a layer boundary: the
// axis-aligned grid shifts its centroids as a whole, the oblique grid does not (ObliqueGrid()).
TEST(VoxelDownsample, ObliqueGridKeepsANoisyPlaneWhereItIs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  std::normal_distribution<double> n(0.0, 0.01);
  const double z0 = 0.0075;
  std::vector<Eigen::Vector3d> pts(200000);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), z0 + n(rng));
  auto mean_z = [&](const std::vector<Eigen::Vector3d>& c) {
    double s = 0;
    for (const auto& p : c) s += p.z();
    return s / double(c.size());
  };
  EXPECT_GT(std::abs(mean_z(VoxelDownsample(pts, 0.03)) - z0), 1e-3);
  EXPECT_LT(std::abs(mean_z(VoxelDownsample(pts, 0.03, ObliqueGrid())) - z0), 2e-4);
  // The identity grid is the plain overload.
  EXPECT_EQ(VoxelDownsample(pts, 0.03, Eigen::Matrix3d::Identity()), VoxelDownsample(pts, 0.03));
}

TEST(GicpCloud, PlaneCovarianceAndNormal) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> plane(500);
  for (auto& p : plane) p = Eigen::Vector3d(u(rng), u(rng), 0.0);
  const GicpCloud c(plane, GicpTestOptions());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(std::abs(c.normals()[i].z()), 1.0, 1e-9);
    EXPECT_NEAR(c.covariances()[i](2, 2), GicpTestOptions().covariance_epsilon, 1e-9);
    EXPECT_NEAR(c.covariances()[i].trace(), 2.0 + GicpTestOptions().covariance_epsilon, 1e-9);
  }
}

// Fine's acceptance asks 5 mm / 0.05° per station; the core must do at least that on a pair.
TEST(AlignGicp, RecoversSyntheticStationPair) {
  const StationPair p = MakeStationPair(0.02);
  const GicpResult r = AlignPoints(p.target, p.source, Perturbed(p.truth), GicpTestOptions());
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationDistance(r.target_from_source, p.truth), 0.005);
  EXPECT_LT(RotationAngle(r.target_from_source, p.truth), 0.05 * kDeg);
  EXPECT_GT(r.num_inliers, static_cast<int>(p.source.size()) / 2);
  EXPECT_GT(r.iterations, 1);
  // The Hessian is the information of a well-constrained pose: symmetric, positive definite.
  EXPECT_TRUE(r.hessian.isApprox(r.hessian.transpose(), 1e-9));
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
  EXPECT_GT(Solver(r.hessian).eigenvalues().minCoeff(), 0.0);
}

TEST(AlignGicp, PointToPlaneRecoversSyntheticStationPair) {
  const StationPair p = MakeStationPair(0.02);
  GicpOptions o = GicpTestOptions();
  o.factor = GicpFactor::kPointToPlane;
  const GicpResult r = AlignPoints(p.target, p.source, Perturbed(p.truth), o);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationDistance(r.target_from_source, p.truth), 0.005);
  EXPECT_LT(RotationAngle(r.target_from_source, p.truth), 0.05 * kDeg);
}

// A fifth of the source moved 0.4 m one way, as if that part of the scene had been shifted
// between scans. Point-to-plane has no covariances to discount such pairs (GICP's reshape
// around the doubled surfaces), so without a kernel they drag the pose along.
TEST(AlignGicp, RobustKernelsResistShiftedClutter) {
  StationPair p = MakeStationPair(0.02);
  for (size_t i = 0; i < p.source.size(); i += 5) p.source[i] += Eigen::Vector3d(0.4, 0.0, 0.0);
  GicpOptions o = GicpTestOptions();
  o.factor = GicpFactor::kPointToPlane;
  const GicpCloud target(p.target, o), source(p.source, o);
  auto error_m = [&](RobustKernel kernel, double width_m) {
    o.robust_kernel = kernel;
    o.robust_kernel_width_m = width_m;
    const GicpResult r = AlignGicp(target, source, Perturbed(p.truth), o);
    EXPECT_TRUE(r.converged) << r.message;
    return TranslationDistance(r.target_from_source, p.truth);
  };
  const double plain = error_m(RobustKernel::kNone, 0.0);
  EXPECT_GT(plain, 0.03);  // the clutter does matter
  EXPECT_LT(error_m(RobustKernel::kHuber, 0.05), 0.5 * plain);
  EXPECT_LT(error_m(RobustKernel::kCauchy, 0.05), 0.01);
}

// The real pair (koide3/small_gicp's data, tests/data/small_gicp_pair/README.md). Its
// reference is itself an alignment, good to ≈2 cm. At 0.25 m voxels GICP (ours and PCL's alike,
// see BENCHMARKS.md) settles ≈0.7° in roll from it: coarse centroids bias that weakly held
// direction. Refining at 0.05 m from there lands within 2 cm / 0.2°, which is what these tests hold
// the core to.
class RealPair : public ::testing::Test {
 protected:
  void SetUp() override {
    raw_target_ = formats::ReadPly(kPairDir + "target.ply").cloud.xyz;
    raw_source_ = formats::ReadPly(kPairDir + "source.ply").cloud.xyz;
    target_ = VoxelDownsample(raw_target_, 0.25);
    source_ = VoxelDownsample(raw_source_, 0.25);
    reference_ = test::ReadMatrix4Text(kPairDir + "T_target_source.txt");
  }

  // 0.25 m voxels / 1 m pairs from the identity, then 0.05 m voxels / 0.5 m pairs.
  GicpResult CoarseToFine(GicpOptions o) const {
    const GicpResult coarse = AlignPoints(target_, source_, Eigen::Isometry3d::Identity(), o);
    EXPECT_TRUE(coarse.converged) << coarse.message;
    o.max_correspondence_distance_m = 0.5;
    return AlignPoints(VoxelDownsample(raw_target_, 0.05), VoxelDownsample(raw_source_, 0.05),
                       coarse.target_from_source, o);
  }

  std::vector<Eigen::Vector3d> raw_target_, raw_source_, target_, source_;
  Eigen::Isometry3d reference_;
};

TEST_F(RealPair, GicpFromIdentityMatchesReference) {
  const GicpResult r = CoarseToFine(GicpTestOptions());
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationDistance(r.target_from_source, reference_), 0.02);
  EXPECT_LT(RotationAngle(r.target_from_source, reference_), 0.2 * kDeg);
}

TEST_F(RealPair, PointToPlaneFromIdentityMatchesReference) {
  GicpOptions o = GicpTestOptions();
  o.factor = GicpFactor::kPointToPlane;
  const GicpResult r = CoarseToFine(o);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationDistance(r.target_from_source, reference_), 0.02);
  EXPECT_LT(RotationAngle(r.target_from_source, reference_), 0.2 * kDeg);
}

TEST_F(RealPair, OneAndTwoThreadsGiveIdenticalResults) {
  GicpOptions o1 = GicpTestOptions();
  GicpOptions o2 = o1;
  o2.num_threads = 2;
  const GicpResult r1 = AlignPoints(target_, source_, Eigen::Isometry3d::Identity(), o1);
  const GicpResult r2 = AlignPoints(target_, source_, Eigen::Isometry3d::Identity(), o2);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.num_inliers, r2.num_inliers);
  EXPECT_EQ(r1.final_error, r2.final_error);
  EXPECT_TRUE(r1.target_from_source.matrix() == r2.target_from_source.matrix());
  EXPECT_TRUE(r1.hessian == r2.hessian);
}

// Source moved 100 m away: nothing within the correspondence distance, so no pose is claimed.
TEST_F(RealPair, NoOverlapIsNotConverged) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(100.0, 0.0, 0.0);
  const GicpResult r = AlignPoints(target_, source_, far, GicpTestOptions());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.num_inliers, 0);
  EXPECT_NE(r.message.find("pairs within"), std::string::npos) << r.message;
  EXPECT_TRUE(r.target_from_source.isApprox(far));
}

// Too few iterations to get there from the identity must be reported, not passed off as done.
TEST_F(RealPair, IterationLimitIsNotConverged) {
  GicpOptions o = GicpTestOptions();
  o.max_iterations = 1;
  const GicpResult r = AlignPoints(target_, source_, Eigen::Isometry3d::Identity(), o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NE(r.message.find("max_iterations"), std::string::npos) << r.message;
}

// On a single plane, GICP weighs in-plane offsets only at the ε level (its covariances keep
// (ε, 1, 1)): the Hessian must show x, y and yaw as ~ε-weak for a pose graph to discount them.
TEST(AlignGicp, HessianShowsWeakDirectionsOfAPlane) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Vector3d> plane(4000);
  for (auto& p : plane) p = Eigen::Vector3d(u(rng), u(rng), 0.0);
  const GicpOptions o = GicpTestOptions();
  const GicpResult r = AlignPoints(plane, plane, Eigen::Isometry3d::Identity(), o);
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(r.hessian).eigenvalues();
  EXPECT_LT(ev[2], 10.0 * o.covariance_epsilon * ev[5]);  // x, y, yaw
  EXPECT_GT(ev[3], 0.1 * ev[5]);                          // z, roll, pitch
}

}  // namespace
}  // namespace hm
