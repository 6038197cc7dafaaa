// The levelled global search (stages/register/levelled_align.cpp): a 2-point RANSAC over yaw
// and translation recovers a known pose from feature matches of which 1 % are right.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "stages/common/geometry.h"
#include "stages/register/register.h"

namespace hm::reg {
namespace {

struct Scene {
  Points source, target;
  std::vector<Match> matches;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
};

// 4 000 points in a 20 × 20 × 3 m box; the target is the source moved by a yaw and a far
// translation, with 1 cm noise. `right` matches pair a point with itself, the rest with a
// random target point.
Scene Make(int right, int total) {
  Scene s;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(-10, 10), z(0, 3);
  std::normal_distribution<double> noise(0, 0.01);
  s.truth.linear() = Eigen::AngleAxisd(2.15, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.truth.translation() = Eigen::Vector3d(30.0, -12.0, 1.5);
  for (int i = 0; i < 4000; ++i) {
    s.source.emplace_back(x(rng), x(rng), z(rng));
    s.target.push_back(s.truth * s.source.back() +
                       Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  std::uniform_int_distribution<int> any(0, 3999);
  for (int i = 0; i < total; ++i) s.matches.push_back({any(rng), i < right ? -1 : any(rng)});
  for (int i = 0; i < right; ++i) s.matches[size_t(i)].target = s.matches[size_t(i)].source;
  return s;
}

TEST(LevelledRansac, RecoversTheYawAndTranslationFromOnePercentRightMatches) {
  const Scene s = Make(40, 4000);
  const LevelledResult r = LevelledRansac(s.target, s.source, s.matches, 200000, 0.15, 1);
  EXPECT_GE(r.inliers, 38);
  EXPECT_LE(r.inliers, 60);  // the right ones, and few wrong ones by chance
  const Eigen::Isometry3d e = s.truth.inverse() * r.target_from_source;
  EXPECT_LT(Eigen::AngleAxisd(e.linear()).angle() / kDeg, 0.2);
  EXPECT_LT(e.translation().norm(), 0.02);
}

TEST(LevelledRansac, SameAnswerWithOneThreadAndFindsNothingInWrongMatches) {
  const Scene s = Make(40, 4000);
  const LevelledResult a = LevelledRansac(s.target, s.source, s.matches, 50000, 0.15, 3);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const LevelledResult b = LevelledRansac(s.target, s.source, s.matches, 50000, 0.15, 3);
  omp_set_num_threads(threads);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_TRUE(a.target_from_source.isApprox(b.target_from_source, 0));
  // The control: without a right match no pose gathers more than chance agreement.
  const Scene wrong = Make(0, 4000);
  const LevelledResult w =
      LevelledRansac(wrong.target, wrong.source, wrong.matches, 200000, 0.15, 1);
  EXPECT_LT(w.inliers, 15);
}

}  // namespace
}  // namespace hm::reg
