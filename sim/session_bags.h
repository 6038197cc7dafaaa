// `simulate --bag DIR`: a simulated session's raw recordings also as ROS 1 bags, the way the
// robot would record them (livox_ros_driver2 topics, a gimbal JointState, a camera), so that
// `hybridmap import` turns them back into a session folder (docs/import.md, "Simulated bags").
// Reads the session folder the simulator has just written: the bags carry the same bytes.
#pragma once

#include <functional>
#include <string>

namespace hm::sim {

struct BagExportSummary {
  int bags = 0;
  long long messages = 0;
  long long bytes = 0;  // sum of the bag files [B]
};

// Writes into bag_dir (existing, empty): run.bag (LiDAR, IMU, camera + exposure),
// station_<sid>.bag per station (LiDAR, JointState, PoseStamped from station.yaml, camera +
// exposure), rig.yaml (session.yaml as the rig file) and import.yaml (the import options these
// bags need). lidar_type: custom (livox_ros_driver2/CustomMsg) | pointcloud2 (the driver's
// PointCloud2 layout). Throws std::exception (formats::FormatError naming the file) on failure,
// std::invalid_argument for a session a bag cannot represent.
BagExportSummary WriteSessionBags(const std::string& session_dir, const std::string& bag_dir,
                                  const std::string& lidar_type,
                                  const std::function<void(const std::string&)>& progress);

// The same into dest (absent or empty), through a sibling temp folder renamed at the end:
// nothing is left at dest on failure.
void WriteBagFolder(const std::string& session_dir, const std::string& dest,
                    const std::string& lidar_type,
                    const std::function<void(const std::string&)>& progress);

}  // namespace hm::sim
