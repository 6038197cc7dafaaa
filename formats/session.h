// The raw session folder, contract v1 (docs/session-format.md): session.yaml and the CSV
// indexes, as typed records. Parsing collects every problem it finds (file, line, message)
// instead of stopping at the first, because ingest reports them all at once.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "formats/calibration.h"

namespace hm::formats {

struct Problem {
  std::string file;  // path as shown to the user
  int line = 0;      // 1-based, 0 = whole file / binary
  std::string message;
  std::string ToString() const;
};

class Diagnostics {
 public:
  void Add(const std::string& file, int line, const std::string& message) {
    problems_.push_back(Problem{file, line, message});
  }
  const std::vector<Problem>& problems() const { return problems_; }
  bool ok() const { return problems_.empty(); }
  size_t size() const { return problems_.size(); }

 private:
  std::vector<Problem> problems_;
};

struct LidarRig {
  std::string model;                 // e.g. "livox-mid360"
  double fov_horizontal_deg = 360;   // [deg]
  double fov_vertical_min_deg = -7;  // [deg] lowest elevation
  double fov_vertical_max_deg = 52;  // [deg] highest elevation
  double range_min_m = 0.1;          // [m]
  double range_max_m = 40;           // [m] at 10 % reflectivity
};

struct CameraRig {
  std::string model;          // e.g. "ring-omni"
  ImageGeometry image;        // rows × cols and ring mask radii [px]
  RingIntrinsics intrinsics;  // initial guess
};

struct GimbalRig {
  Eigen::Isometry3d base_from_yaw = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d yaw_from_pitch = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pitch_from_lidar = Eigen::Isometry3d::Identity();
  double encoder_sigma_deg = 0.3;  // [deg] 1σ encoder angle error
};

struct ImuRig {
  std::string acc_unit = "g";  // "g" or "m/s2"
  Eigen::Isometry3d lidar_from_imu = Eigen::Isometry3d::Identity();
};

struct Georeference {
  bool present = false;
  double lat_deg = 0, lon_deg = 0, h_m = 0;  // WGS84 origin of the map frame
  double heading_deg = 0;  // azimuth of the map x axis, clockwise from north [deg]
  std::string crs;         // e.g. "EPSG:32650"
};

struct Roi {
  bool present = false;
  std::vector<Eigen::Vector2d> polygon;  // map frame [m], ≥ 3 vertices
  double z_min = 0, z_max = 0;           // [m]
};

struct CalibrationCapture {
  bool present = false;
  std::string station;  // station id
  int state = 0;        // gimbal state index
};

struct SessionMeta {
  int format_version = 1;
  std::string session_id, site, recorded_at;
  LidarRig lidar;
  CameraRig camera;
  // camera_from_lidar initial guess, given as rx ry rz [rad], tx ty tz [m]; R = Rz·Ry·Rx.
  double camera_from_lidar_rxyz[3] = {0, 0, 0};
  double camera_from_lidar_txyz[3] = {0, 0, 0};
  GimbalRig gimbal;
  ImuRig imu;
  Georeference georeference;
  Roi roi;
  CalibrationCapture calibration;

  Eigen::Isometry3d CameraFromLidarInitial() const;
};

// Parses session.yaml (already loaded); every problem goes to diag with `file` and the line.
SessionMeta SessionMetaFromYaml(const YAML::Node& n, const std::string& file, Diagnostics* diag);
YAML::Node SessionMetaToYaml(const SessionMeta& m);

// Rows of the CSV indexes (file columns are relative, see docs/session-format.md).
struct FrameRow {
  long long id = 0;
  double stamp = 0;  // session clock [s]
  std::string file;  // relative to lidar/frames/
  int line = 0;
};
struct ImuSample {
  double stamp = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // [rad/s]
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   // [g] or [m/s²] per session.yaml
};
struct ImageRow {
  double stamp = 0;
  std::string file;  // relative to camera/
  double exposure_us = 0;
  int line = 0;
};
struct ScanRow {
  int state = 0;
  double pitch_deg = 0, yaw_deg = 0;  // encoder angles [deg]
  double stamp_start = 0, stamp_end = 0;
  std::string file;  // relative to stations/<sid>/scans/
  int line = 0;
};
struct StationImageRow {
  int state = 0;
  std::string file;  // relative to stations/<sid>/images/
  double exposure_us = 0;
  int line = 0;
};
struct Station {
  std::string id;
  bool has_pose = false;  // station.yaml present
  Eigen::Isometry3d map_from_base = Eigen::Isometry3d::Identity();
  std::vector<ScanRow> scans;
  std::vector<StationImageRow> images;
};
struct TlsScan {
  std::string file;    // relative to tls/
  std::string format;  // ptx | e57 | ply | las | pcd
};
struct TlsInfo {
  bool present = false;
  std::vector<TlsScan> scans;
  bool has_initial_guess = false;
  Eigen::Isometry3d tls_from_map_initial = Eigen::Isometry3d::Identity();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> control_points;  // (map, tls) [m]
};

// Writers used by the simulator and by tests (atomic; the same column order ingest expects).
void WriteSessionYaml(const std::string& path, const SessionMeta& m);
void WriteFramesCsv(const std::string& path, const std::vector<FrameRow>& rows);
void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& rows);
// Reads an imu.csv written by WriteImuCsv (columns stamp, gx, gy, gz, ax, ay, az in any order,
// others ignored): every cell a finite number, else FormatError naming the file, the line and
// the column. Units as written; stamps are not checked for order (ingest checks the raw file).
std::vector<ImuSample> ReadImuCsv(const std::string& path);
void WriteImagesCsv(const std::string& path, const std::vector<ImageRow>& rows);
void WriteScansCsv(const std::string& path, const std::vector<ScanRow>& rows);
void WriteStationImagesCsv(const std::string& path, const std::vector<StationImageRow>& rows);
void WriteStationYaml(const std::string& path, const Station& s);
void WriteTlsYaml(const std::string& path, const TlsInfo& t);

}  // namespace hm::formats
