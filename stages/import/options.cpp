// import's options (the `import:` section of configs/defaults.yaml).
#include "stages/import/import.h"

namespace hm::importer {

void ImportOptions::Bind(OptionBinder& b) {
  b.String("lidar_topic", &lidar_topic,
           "LiDAR topic: livox_ros_driver2/CustomMsg or sensor_msgs/PointCloud2");
  b.String("imu_topic", &imu_topic, "IMU topic (sensor_msgs/Imu) of the mobile run");
  b.String("camera_topic", &camera_topic,
           "Camera topic: sensor_msgs/CompressedImage or sensor_msgs/Image; \"\" = no camera");
  b.String("exposure_topic", &exposure_topic,
           "Exposure topic (std_msgs/Float64 or Float32; the latest value at or before each "
           "image); \"\" = exposure_us for every image");
  b.Double("exposure_scale_us", &exposure_scale_us, "us per unit",
           "exposure_topic value x this = exposure", 1e-9, 1e9);
  b.Double("exposure_us", &exposure_us, "us", "Exposure written when exposure_topic is \"\"", 1e-3,
           1e8);
  b.String("joint_topic", &joint_topic, "Gimbal encoder topic (sensor_msgs/JointState), stations");
  b.String("yaw_joint", &yaw_joint, "JointState name of the yaw axis (position in rad)");
  b.String("pitch_joint", &pitch_joint, "JointState name of the pitch axis (position in rad)");
  b.String("pose_topic", &pose_topic,
           "Robot base pose in the map frame at a station (geometry_msgs/PoseStamped, "
           "map_from_base; the last message) -> station.yaml; \"\" = no station.yaml");
  b.Double("gimbal_tolerance_deg", &gimbal_tolerance_deg, "deg",
           "A gimbal state: yaw and pitch stay within this of the state's first sample", 1e-6, 10);
  b.Double("gimbal_min_state_s", &gimbal_min_state_s, "s",
           "A gimbal state lasts at least this long (shorter runs are motion)", 0, 3600);
  b.String("drop_noise", &drop_noise,
           "Drop points whose Livox tag marks noise with at least this confidence (none keeps "
           "every point)",
           {"none", "high", "moderate", "low"});
  b.String("pcd_encoding", &pcd_encoding, "PCD DATA of the frames and scans written",
           {"binary", "binary_compressed"});
}

bool ImportOptions::Check(std::string* why) const {
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string*>{"lidar_topic", &lidar_topic},
        {"imu_topic", &imu_topic},
        {"joint_topic", &joint_topic},
        {"yaw_joint", &yaw_joint},
        {"pitch_joint", &pitch_joint}}) {
    if (value->empty()) {
      *why = std::string(key) + " must not be empty";
      return false;
    }
  }
  if (yaw_joint == pitch_joint) {
    *why = "yaw_joint and pitch_joint must differ";
    return false;
  }
  return true;
}

}  // namespace hm::importer
