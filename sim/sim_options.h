// Every parameter of a simulated session, grouped as in configs/simulate.yaml (where the
// defaults and their documentation live; these structs only mirror them).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/camera.h"
#include "sim/imu.h"
#include "sim/lidar.h"
#include "sim/scene.h"
#include "sim/trajectory.h"

namespace hm::sim {

struct GimbalOptions {
  std::vector<double> base_from_yaw_t_m = {0, 0, 0.55};        // yaw axis origin in base [m]
  std::vector<double> yaw_from_pitch_t_m = {0, 0, 0.12};       // pitch axis origin in yaw [m]
  std::vector<double> pitch_from_lidar_t_m = {0.03, 0, 0.05};  // lidar origin in pitch [m]
  double encoder_sigma_deg = 0.3;  // true angle − encoder reading, 1σ [deg]
};

struct StationOptions {
  int count = 2;  // auto-placed stations (ignored with --stations) [-]
  std::vector<double> pitch_deg = {0, 45, 90, 135, 180};  // commanded pitch per state [deg]
  std::vector<double> yaw_deg = {0, 0, 0, 0, 0};          // commanded yaw per state [deg]
  double state_s = 1.0;          // integration time per gimbal state (T) [s]
  double settle_s = 1.0;         // gimbal move + settle time between states [s]
  double transit_s = 20;         // unrecorded drive from one station to the next [s]
  int calibration_state = 0;     // gimbal state of the calibration capture [-]
  double guess_sigma_m = 0.05;   // station.yaml position error 1σ per axis in x, y [m]
  double guess_sigma_deg = 1.0;  // station.yaml heading error 1σ [deg]
};

struct TlsOptions {
  int count = 1;                   // tripod scans (0 = no TLS reference) [-]
  double step_deg = 0.5;           // angular step in azimuth and elevation [deg]
  double elevation_min_deg = -60;  // lowest elevation (tripod shadow below) [deg]
  double elevation_max_deg = 90;   // [deg]
  double range_sigma_m = 0.0015;   // range noise 1σ [m]
  double angle_sigma_deg = 0.002;  // direction noise 1σ [deg]
  double height_m = 1.5;           // scanner centre above the floor [m]
  double offset_m = 30;            // tls_from_map translation: up to this far [m]
  bool initial_guess = true;       // write a rough tls_from_map guess into tls/tls.yaml
  double guess_rot_deg = 2;        // rotation error of that guess [deg]
  double guess_trans_m = 0.5;      // translation error of that guess [m]
  std::string format = "e57";      // what tls.yaml lists: e57 (one file) | ptx (one per scan)
  double e57_resolution_m = 1e-4;  // E57 coordinate step [m]
};

struct PerturbOptions {
  double rot_deg = 1.5;  // camera_from_lidar: truth − guess per axis, |·| in [½, 1]× this [deg]
  double trans_m = 0.03;  // camera_from_lidar translation, per axis, same rule [m]
  double centre_px = 5;   // u0, v0: same rule [px]
  double affine = 0.002;  // c − 1, d, e of the truth: uniform in ± this [-]
};

// The session's georeference (session.yaml `georeference`, docs/session-format.md).
struct GeoreferenceOptions {
  bool enabled = false;    // write the section [-]
  double lat_deg = 0;      // map origin latitude, WGS 84 [deg]
  double lon_deg = 0;      // map origin longitude, WGS 84 [deg]
  double h_m = 0;          // map origin ellipsoidal height [m]
  double heading_deg = 0;  // azimuth of the map x axis, clockwise from north [deg]
  std::string crs;         // "EPSG:326zz" / "EPSG:327zz" [-]
};

struct SimOptions {
  std::string preset;                 // tiny | demo | full (informative)
  uint64_t seed = 0;                  // master seed [-]
  double clock_start_s = 1797062400;  // session clock at the run's start (Unix time) [s]
  std::string recorded_at = "2026-12-12T08:00:00Z";  // ISO 8601 UTC of clock_start_s
  SceneOptions scene;
  RobotOptions robot;
  LidarOptions lidar;
  ImuOptions imu;
  CameraOptions camera;
  GimbalOptions gimbal;
  StationOptions station;
  TlsOptions tls;
  PerturbOptions perturb;
  GeoreferenceOptions georeference;
};

// A viewpoint where the robot stands for a stationary scan (map frame).
struct Viewpoint {
  std::string id;
  double x = 0, y = 0, z = 0;  // base origin [m]
  double yaw_deg = 0;          // base heading about z [deg]
};

}  // namespace hm::sim
