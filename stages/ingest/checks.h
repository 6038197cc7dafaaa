// Pure checks of ingest: no files, no paths. Each returns human-readable problems (without the
// file name, which the caller adds) so that ingest can report every problem at once.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "formats/point_cloud.h"

namespace hm::ingest {

// A problem at a row (index into the input), with a message.
struct RowProblem {
  size_t row = 0;
  std::string message;
};

// Stamps must be finite and strictly increasing.
std::vector<RowProblem> CheckStamps(const std::vector<double>& stamps);

// Gaps between consecutive stamps larger than max_gap_s (reported as problems).
std::vector<RowProblem> CheckGaps(const std::vector<double>& stamps, double max_gap_s);

struct ImuUnitVerdict {
  double median_norm = 0;      // median |a| in the declared unit
  double g_measured_mps2 = 0;  // that median converted to m/s²
  bool ok = false;
  std::string message;  // why not ok, e.g. "looks like m/s² but session.yaml says g"
};
// The median acceleration norm of a robot that mostly drives on a floor is ≈ 1 g; a value that
// is 9.81 times too large or small means the declared unit is wrong.
ImuUnitVerdict CheckImuUnit(const std::vector<Eigen::Vector3d>& acc, const std::string& unit,
                            double tolerance);

struct CloudStats {
  size_t points = 0;
  size_t non_finite = 0;        // points with a NaN/inf coordinate, intensity or t
  double t_min = 0, t_max = 0;  // per-point time range [s]
  double intensity_min = 0, intensity_max = 0;
  double range_max = 0;  // [m]
};
// Requires fields intensity and t (the session contract; t only when require_time: station
// scans may lack it, docs/session-format.md); `missing` lists absent fields.
CloudStats ComputeCloudStats(const formats::PointCloud& cloud, std::vector<std::string>* missing,
                             bool require_time = true);

// Problems of a LiDAR cloud against the contract: fields, finiteness, point count, t range.
std::vector<std::string> CheckCloud(const formats::PointCloud& cloud, size_t min_points,
                                    double t_max_allowed, double t_min_allowed, CloudStats* stats,
                                    bool require_time = true);

// Median of consecutive differences (e.g. sensor period) [s]; 0 for fewer than 2 stamps.
double MedianPeriod(const std::vector<double>& stamps);

}  // namespace hm::ingest
