#include "stages/coarse/evaluation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/common/geometry.h"

namespace hm::coarse {

Eigen::Isometry3d InterpolateTrajectory(const std::vector<formats::StampedPose>& traj,
                                        double stamp) {
  if (traj.empty()) throw std::invalid_argument("empty trajectory");
  if (stamp <= traj.front().stamp) return traj.front().pose;
  if (stamp >= traj.back().stamp) return traj.back().pose;
  auto it = std::upper_bound(traj.begin(), traj.end(), stamp,
                             [](double v, const formats::StampedPose& p) { return v < p.stamp; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return Interpolate(a.pose, b.pose, (stamp - a.stamp) / (b.stamp - a.stamp));
}

TrajectoryErrors EvaluateTrajectory(const std::vector<formats::StampedPose>& estimate,
                                    const std::vector<formats::StampedPose>& truth,
                                    double rpe_distance_m) {
  TrajectoryErrors e;
  std::vector<Eigen::Isometry3d> est, tru;
  for (const auto& p : estimate) {
    if (truth.empty() || p.stamp < truth.front().stamp || p.stamp > truth.back().stamp) continue;
    est.push_back(p.pose);
    tru.push_back(InterpolateTrajectory(truth, p.stamp));
  }
  const size_t n = est.size();
  if (n < 3) throw std::invalid_argument("fewer than 3 estimated poses overlap the truth");
  e.matched = static_cast<int>(n);
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (size_t i = 0; i < n; ++i) {
    src.col(static_cast<Eigen::Index>(i)) = est[i].translation();
    dst.col(static_cast<Eigen::Index>(i)) = tru[i].translation();
  }
  e.truth_from_estimate.matrix() = Eigen::umeyama(src, dst, false);
  double s2 = 0, s2u = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = ((e.truth_from_estimate * est[i]).translation() - tru[i].translation()).norm();
    s2 += d * d;
    s2u += (est[i].translation() - tru[i].translation()).squaredNorm();
    e.ate_max_m = std::max(e.ate_max_m, d);
  }
  e.ate_rmse_m = std::sqrt(s2 / static_cast<double>(n));
  e.ate_unaligned_rmse_m = std::sqrt(s2u / static_cast<double>(n));
  // Cumulative path length along the truth.
  std::vector<double> s(n, 0.0);
  for (size_t i = 1; i < n; ++i) {
    s[i] = s[i - 1] + (tru[i].translation() - tru[i - 1].translation()).norm();
  }
  e.path_length_m = s.back();
  double sum_t = 0, sum_r = 0;
  size_t j = 0;
  for (size_t i = 0; i < n; ++i) {
    j = std::max(j, i + 1);
    while (j < n && s[j] - s[i] < rpe_distance_m) ++j;
    if (j >= n) break;
    const Eigen::Isometry3d dt = tru[i].inverse() * tru[j];
    const Eigen::Isometry3d de = est[i].inverse() * est[j];
    const Eigen::Isometry3d err = dt.inverse() * de;
    const double dist = s[j] - s[i];
    const double pct = 100.0 * err.translation().norm() / dist;
    sum_t += pct;
    sum_r += Eigen::AngleAxisd(err.linear()).angle() / kDeg * rpe_distance_m / dist;
    e.rpe_trans_max_pct = std::max(e.rpe_trans_max_pct, pct);
    ++e.rpe_pairs;
  }
  if (e.rpe_pairs > 0) {
    e.rpe_trans_pct = sum_t / e.rpe_pairs;
    e.rpe_rot_deg = sum_r / e.rpe_pairs;
  }
  return e;
}

}  // namespace hm::coarse
