// import: field recordings (ROS 1 or ROS 2 bags from livox_ros_driver2, a gimbal's JointState,
// a ring camera) → a raw session folder v1 (docs/session-format.md) that ingest accepts. Not a
// stage of the chain: it makes the chain's input. Reference: docs/import.md.
#pragma once

#include <spdlog/spdlog.h>

#include <string>
#include <utility>
#include <vector>

#include "stages/common/options.h"

namespace hm::importer {

struct ImportOptions : StageOptions {
  std::string lidar_topic;      // CustomMsg or PointCloud2 (Livox layout) [-]
  std::string imu_topic;        // sensor_msgs/Imu, mobile run only [-]
  std::string camera_topic;     // CompressedImage or Image; "" = no camera [-]
  std::string exposure_topic;   // std_msgs/Float64|Float32 exposure; "" = exposure_us [-]
  double exposure_scale_us;     // exposure_topic value × this = exposure [µs per unit]
  double exposure_us;           // exposure written when exposure_topic is "" [µs]
  std::string joint_topic;      // sensor_msgs/JointState of the gimbal, station bags [-]
  std::string yaw_joint;        // JointState name of the yaw axis (position in rad) [-]
  std::string pitch_joint;      // JointState name of the pitch axis (position in rad) [-]
  std::string pose_topic;       // geometry_msgs/PoseStamped map_from_base, stations; "" = none [-]
  double gimbal_tolerance_deg;  // both angles within this of the state's first sample [deg]
  double gimbal_min_state_s;    // a stable state lasts at least this long [s]
  std::string drop_noise;       // Livox tag noise to drop: none | high | moderate | low [-]
  std::string pcd_encoding;     // binary | binary_compressed [-]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

struct ImportRequest {
  std::string run_bag;                                        // the mobile run
  std::vector<std::pair<std::string, std::string>> stations;  // (station id, bag), one per setup
  std::string rig_yaml;  // rig: section (+ optional roi, georeference, calibration, ids)
  std::string out;       // session folder to create (absent or empty)
};

struct ImportResult {
  size_t frames = 0, imu_samples = 0, images = 0, points = 0, dropped_noise = 0;
  size_t stations = 0, scans = 0, station_images = 0;
  size_t bag_bytes = 0;  // sum of the bags' file sizes
  std::string session_id;
};

// Reads the bags and writes the session folder: everything goes to a hidden sibling folder,
// renamed onto `out` at the end; on any error that folder is removed and the error rethrown
// (formats::FormatError naming the bag, topic and message index, or DataError).
ImportResult ImportSession(const ImportRequest& req, const ImportOptions& opt, spdlog::logger* log);

// `hybridmap import ...` for the command table.
int RunImport(int argc, char** argv);

}  // namespace hm::importer
