#include "stages/ingest/checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "stages/common/geometry.h"

namespace hm::ingest {
namespace {
std::string Num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
}  // namespace

std::vector<RowProblem> CheckStamps(const std::vector<double>& stamps) {
  std::vector<RowProblem> out;
  for (size_t i = 0; i < stamps.size(); ++i) {
    if (!std::isfinite(stamps[i])) {
      out.push_back({i, "stamp is not a finite number"});
      continue;
    }
    if (i > 0 && std::isfinite(stamps[i - 1]) && stamps[i] <= stamps[i - 1]) {
      out.push_back({i, "non-monotonic stamp " + Num(stamps[i]) + " after " + Num(stamps[i - 1])});
    }
  }
  return out;
}

std::vector<RowProblem> CheckGaps(const std::vector<double>& stamps, double max_gap_s) {
  std::vector<RowProblem> out;
  for (size_t i = 1; i < stamps.size(); ++i) {
    double gap = stamps[i] - stamps[i - 1];
    if (std::isfinite(gap) && gap > max_gap_s) {
      out.push_back(
          {i, "gap of " + Num(gap) + " s before this row exceeds " + Num(max_gap_s) + " s"});
    }
  }
  return out;
}

ImuUnitVerdict CheckImuUnit(const std::vector<Eigen::Vector3d>& acc, const std::string& unit,
                            double tolerance) {
  ImuUnitVerdict v;
  if (acc.empty()) {
    v.message = "no IMU samples";
    return v;
  }
  std::vector<double> norms;
  norms.reserve(acc.size());
  for (const auto& a : acc) norms.push_back(a.norm());
  std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
  v.median_norm = norms[norms.size() / 2];
  const double scale = unit == "g" ? kStandardGravity : 1.0;
  v.g_measured_mps2 = v.median_norm * scale;
  const double rel = std::abs(v.g_measured_mps2 - kStandardGravity) / kStandardGravity;
  v.ok = rel <= tolerance;
  if (!v.ok) {
    // The value the data would have in the other unit, compared with 1 g there.
    const double other = unit == "g" ? v.median_norm / kStandardGravity : v.median_norm;
    const bool swapped = std::abs(other - 1.0) <= tolerance;
    v.message = "median |acc| is " + Num(v.median_norm) + " " + unit + " (" +
                Num(v.g_measured_mps2) + " m/s²), expected about 1 g at rest";
    if (swapped) {
      v.message += unit == "g" ? ": the data look like m/s2 but rig.imu.acc_unit says g"
                               : ": the data look like g but rig.imu.acc_unit says m/s2";
    }
  }
  return v;
}

CloudStats ComputeCloudStats(const formats::PointCloud& cloud, std::vector<std::string>* missing,
                             bool require_time) {
  CloudStats s;
  s.points = cloud.size();
  const formats::ScalarField* in = cloud.Find("intensity");
  const formats::ScalarField* t = cloud.Find("t");
  if (!in) missing->push_back("intensity");
  if (!t && require_time) missing->push_back("t");
  bool first = true;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.xyz[i];
    const double ti = t ? t->values[i] : 0.0, ii = in ? in->values[i] : 0.0;
    if (!p.allFinite() || !std::isfinite(ti) || !std::isfinite(ii)) {
      ++s.non_finite;
      continue;
    }
    if (first) {
      s.t_min = s.t_max = ti;
      s.intensity_min = s.intensity_max = ii;
      first = false;
    }
    s.t_min = std::min(s.t_min, ti);
    s.t_max = std::max(s.t_max, ti);
    s.intensity_min = std::min(s.intensity_min, ii);
    s.intensity_max = std::max(s.intensity_max, ii);
    s.range_max = std::max(s.range_max, p.norm());
  }
  return s;
}

std::vector<std::string> CheckCloud(const formats::PointCloud& cloud, size_t min_points,
                                    double t_max_allowed, double t_min_allowed, CloudStats* stats,
                                    bool require_time) {
  std::vector<std::string> out;
  std::vector<std::string> missing;
  *stats = ComputeCloudStats(cloud, &missing, require_time);
  for (const auto& f : missing) {
    out.push_back("missing field '" + f + "' (need x y z intensity" +
                  (require_time ? " t" : "; t optional in a station scan") +
                  "; other tools' names: docs/session-format.md)");
  }
  if (cloud.size() == 0) {
    out.push_back("empty frame: no points");
  } else if (cloud.size() < min_points) {
    out.push_back("only " + std::to_string(cloud.size()) +
                  " points (ingest.min_points_per_cloud = " + std::to_string(min_points) + ")");
  }
  if (stats->non_finite > 0) {
    out.push_back(std::to_string(stats->non_finite) + " points with NaN or infinite values");
  }
  if (missing.empty() && stats->points > stats->non_finite) {
    if (stats->t_min < t_min_allowed || stats->t_max > t_max_allowed) {
      out.push_back("per-point t spans [" + Num(stats->t_min) + ", " + Num(stats->t_max) +
                    "] s, outside [" + Num(t_min_allowed) + ", " + Num(t_max_allowed) +
                    "] (t is seconds since the frame's stamp)");
    }
    if (stats->intensity_min < 0 || stats->intensity_max > 255) {
      out.push_back("intensity outside 0..255");
    }
  }
  return out;
}

double MedianPeriod(const std::vector<double>& stamps) {
  if (stamps.size() < 2) return 0;
  std::vector<double> d;
  for (size_t i = 1; i < stamps.size(); ++i) d.push_back(stamps[i] - stamps[i - 1]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace hm::ingest
