// The robot's mobile run: a path through the building (a C² cubic B-spline over a control
// polygon), driven with a speed profile that respects longitudinal and lateral acceleration
// limits, after a static hold (what LiDAR-inertial odometry needs to initialise).
// The base stays level (z = 0, roll = pitch = 0) because the path keeps to flat floor.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sim/scene.h"

namespace hm::sim {

struct RobotOptions {
  double speed_m_s;           // cruise speed [m/s]
  double accel_m_s2;          // longitudinal acceleration limit [m/s²]
  double lateral_accel_m_s2;  // lateral acceleration limit in turns [m/s²]
  double path_length_m;       // the run goes on (room after room, lap after lap) until
                              // the control polygon is at least this long [m]
  double loop_inset_m;        // distance of the in-room loop from the walls [m]
  double spacing_m;           // control-polygon subdivision: smaller = tighter corners [m]
  double hold_s;              // static time at the start and at the end [s]
};

// Control polygon (building frame, [m]) of the run for this scene.
std::vector<Eigen::Vector2d> PlanPath(const Scene& scene, const RobotOptions& o);

class Trajectory {
 public:
  // Throws std::invalid_argument for fewer than 2 distinct points.
  Trajectory(const std::vector<Eigen::Vector2d>& polygon, const RobotOptions& o);

  double duration() const { return duration_; }  // hold + drive + hold [s]
  double length() const { return length_; }      // driven arc length [m]
  // building_from_base(t) for t in [0, duration] (clamped outside), t from the run's start.
  Eigen::Isometry3d BuildingFromBase(double t) const;
  // map_from_base(t): the map frame is the base at t = 0 (FRAMES.md).
  Eigen::Isometry3d MapFromBase(double t) const { return map_from_building_ * BuildingFromBase(t); }
  const Eigen::Isometry3d& map_from_building() const { return map_from_building_; }
  double max_speed() const { return max_speed_; }  // [m/s] reached

 private:
  void Eval(double U, Eigen::Vector2d* p, Eigen::Vector2d* d1, Eigen::Vector2d* d2) const;
  double UFromS(double s) const;
  double SFromT(double t_drive) const;

  std::vector<Eigen::Vector2d> q_;                // B-spline control points (ends mirrored)
  std::vector<double> table_u_, table_s_;         // arc length s(U)
  std::vector<double> prof_t_, prof_s_, prof_v_;  // speed profile (drive time, s, v)
  double hold_ = 0, drive_ = 0, duration_ = 0, length_ = 0, max_speed_ = 0;
  Eigen::Isometry3d map_from_building_ = Eigen::Isometry3d::Identity();
};

}  // namespace hm::sim
