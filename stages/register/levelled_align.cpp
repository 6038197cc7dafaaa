// Global alignment of two levelled clouds: a 2-point RANSAC over yaw and translation (4 DoF)
// on feature matches. Pure: points and matches in, pose out.
//
// Why 4 DoF: the map's z is gravity (coarse's LIO estimates it) and a surveyor's TLS compensates
// its tilt, so tls_from_map is a rotation about z and a translation, up to a small tilt that
// GICP removes. A hypothesis then needs 2 matches instead of 3: with a share w of correct
// matches, a sample is all-correct with probability w² instead of w³ (at w = 0.05, 20× more
// often), and the pair's own consistency (same horizontal distance, same height difference
// in both clouds) rejects most wrong samples before they are scored.
#include <algorithm>
#include <cmath>
#include <utility>

#include "stages/register/register.h"

namespace hm::reg {
namespace {

// The shortest horizontal baseline of a sample: the yaw from a shorter one is too uncertain
// (1 cm of position error on 0.5 m is 1.1°, inside GICP's basin; on 0.1 m it is 5.7°).
constexpr double kMinBaselineM = 0.5;

Eigen::Isometry3d YawPose(double yaw, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// Least-squares yaw and translation over the given matches (2-D Procrustes on x, y after
// removing the centroids; z from the centroids).
Eigen::Isometry3d FitYawPose(const Points& target, const Points& source,
                             const std::vector<Match>& m, const std::vector<int>& use) {
  Eigen::Vector3d ct = Eigen::Vector3d::Zero(), cs = Eigen::Vector3d::Zero();
  for (int i : use) {
    ct += target[static_cast<size_t>(m[static_cast<size_t>(i)].target)];
    cs += source[static_cast<size_t>(m[static_cast<size_t>(i)].source)];
  }
  ct /= double(use.size());
  cs /= double(use.size());
  double sin_sum = 0, cos_sum = 0;
  for (int i : use) {
    const Eigen::Vector3d a = source[static_cast<size_t>(m[static_cast<size_t>(i)].source)] - cs;
    const Eigen::Vector3d b = target[static_cast<size_t>(m[static_cast<size_t>(i)].target)] - ct;
    cos_sum += a.x() * b.x() + a.y() * b.y();
    sin_sum += a.x() * b.y() - a.y() * b.x();
  }
  const double yaw = std::atan2(sin_sum, cos_sum);
  const Eigen::Isometry3d R = YawPose(yaw, Eigen::Vector3d::Zero());
  return YawPose(yaw, ct - R * cs);
}

std::vector<int> Inliers(const Points& target, const Points& source, const std::vector<Match>& m,
                         const Eigen::Isometry3d& T, double dist) {
  std::vector<int> in;
  const double d2 = dist * dist;
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d e =
        T * source[static_cast<size_t>(m[i].source)] - target[static_cast<size_t>(m[i].target)];
    if (e.squaredNorm() < d2) in.push_back(static_cast<int>(i));
  }
  return in;
}

}  // namespace

LevelledResult LevelledRansac(const Points& target, const Points& source,
                              const std::vector<Match>& matches, int iterations,
                              double inlier_distance_m, uint64_t seed) {
  LevelledResult r;
  const size_t n = matches.size();
  if (n < 2) return r;
  // Sample k is drawn from its own generator state (splitmix64 of seed and k), so that the
  // answer does not depend on the number of threads; ties go to the earlier sample.
  auto sample = [&](long k) {
    uint64_t z = seed + 0x9e3779b97f4a7c15ull * static_cast<uint64_t>(k + 1);
    auto next = [&z]() {
      uint64_t x = (z += 0x9e3779b97f4a7c15ull);
      x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
      x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
      return x ^ (x >> 31);
    };
    const size_t i = static_cast<size_t>(next() % n), j = static_cast<size_t>(next() % n);
    return std::make_pair(i, j);
  };
  const double eps = inlier_distance_m, eps2 = eps * eps;
  long best_count = -1, best_sample = -1;
  Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
#pragma omp parallel
  {
    long my_count = -1, my_sample = -1;
    Eigen::Isometry3d my_best = Eigen::Isometry3d::Identity();
#pragma omp for schedule(dynamic, 256)
    for (long k = 0; k < iterations; ++k) {
      const auto [i, j] = sample(k);
      if (i == j) continue;
      const Eigen::Vector3d& sa = source[static_cast<size_t>(matches[i].source)];
      const Eigen::Vector3d& sb = source[static_cast<size_t>(matches[j].source)];
      const Eigen::Vector3d& ta = target[static_cast<size_t>(matches[i].target)];
      const Eigen::Vector3d& tb = target[static_cast<size_t>(matches[j].target)];
      const Eigen::Vector3d ds = sb - sa, dt = tb - ta;
      const double hs = ds.head<2>().norm(), ht = dt.head<2>().norm();
      // A rigid yaw motion keeps the horizontal distance and the height difference.
      if (hs < kMinBaselineM || std::abs(hs - ht) > 2 * eps || std::abs(ds.z() - dt.z()) > 2 * eps)
        continue;
      const double yaw = std::atan2(dt.y(), dt.x()) - std::atan2(ds.y(), ds.x());
      const Eigen::Isometry3d R = YawPose(yaw, Eigen::Vector3d::Zero());
      const Eigen::Isometry3d T = YawPose(yaw, 0.5 * (ta + tb) - R * (0.5 * (sa + sb)));
      long count = 0;
      for (size_t q = 0; q < n; ++q) {
        const Eigen::Vector3d e = T * source[static_cast<size_t>(matches[q].source)] -
                                  target[static_cast<size_t>(matches[q].target)];
        count += e.squaredNorm() < eps2;
      }
      if (count > my_count || (count == my_count && k < my_sample)) {
        my_count = count;
        my_sample = k;
        my_best = T;
      }
    }
#pragma omp critical
    if (my_count > best_count || (my_count == best_count && my_sample < best_sample)) {
      best_count = my_count;
      best_sample = my_sample;
      best = my_best;
    }
  }
  if (best_count < 2) return r;
  // Polish: refit on the inliers, recollect, a few times (the inlier set grows as the pose
  // improves).
  Eigen::Isometry3d T = best;
  std::vector<int> in = Inliers(target, source, matches, T, eps);
  for (int round = 0; round < 5 && in.size() >= 2; ++round) {
    T = FitYawPose(target, source, matches, in);
    std::vector<int> next = Inliers(target, source, matches, T, eps);
    if (next == in) break;
    in.swap(next);
  }
  r.target_from_source = T;
  r.inliers = static_cast<int>(in.size());
  r.hypothesis_inliers = static_cast<int>(best_count);
  return r;
}

}  // namespace hm::reg
