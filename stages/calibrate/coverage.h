// Where the intrinsics are supported: the ring's cells (bands of the angle θ from the optical
// axis × sectors of azimuth, on the camera's viewing sphere) that hold projected LiDAR edge
// points in some view. r(θ) and the centre are only constrained where such points fall; a band
// of the ring without any is extrapolated by the polynomial. Eigen-only.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "formats/calibration.h"

namespace hm::calibrate {

struct CoverageOptions {
  int bands = 0;       // bands of θ over the ring, equal steps [-]
  int sectors = 0;     // azimuth sectors [-]
  int min_points = 0;  // a cell holding at least this many projected points is covered [-]
};

struct RingCoverage {
  int bands = 0, sectors = 0;
  double theta_min_deg = 0, theta_max_deg = 0;  // the ring's θ range (camera frame) [deg]
  std::vector<int> counts;    // points per cell, band-major (band 0 at theta_min) [-]
  std::vector<double> area;   // each cell's share of the ring's pixel area [-]
  std::vector<char> covered;  // counts ≥ min_points
  double covered_share = 0;   // share of the ring's pixel area in covered cells [-]
  // The θ extent of the covered cells as camera-frame elevation 90° − θ [deg]; NaN when none.
  double elevation_min_deg = 0, elevation_max_deg = 0;

  int Cell(double theta_rad, double phi_rad) const;  // −1 outside the ring's θ range
  // True when the camera-frame ray lies in a covered cell.
  bool Covered(const Eigen::Vector3d& ray) const;
  double BandElevationDeg(int band) const;  // elevation 90° − θ at the band's middle [deg]
};

// Counts, over the views (each a lidar_from_ref), the points of `points` (reference lidar
// frame) that `cal` projects into its ring. `visible[k]` (when not empty) keeps view k's
// points the camera sees (VisibleFromCamera).
RingCoverage ComputeCoverage(const std::vector<Eigen::Isometry3d>& lidar_from_ref,
                             const std::vector<Eigen::Vector3d>& points,
                             const std::vector<std::vector<char>>& visible,
                             const formats::Calibration& cal, const CoverageOptions& o);

}  // namespace hm::calibrate
