// LiDAR messages → points with per-point time, and the Livox tag noise filter. No I/O.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/ros1_msgs.h"

namespace hm::importer {

// One LiDAR message: the frame stamp and its points, with time relative to the stamp.
struct LidarFrame {
  int64_t stamp_ns = 0;  // header.stamp [ns]
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> intensity;  // 0..255
  std::vector<int64_t> t_ns;     // [ns] since stamp_ns (empty when the message has no time)
  std::vector<uint8_t> tag;      // Livox tag (empty when the message has none)
};

// livox_ros_driver2/CustomMsg: point time = timebase + offset_time; intensity = reflectivity.
LidarFrame FrameFromCustomMsg(const formats::LivoxCustomMsg& m);

// sensor_msgs/PointCloud2. Fields by name (docs/import.md, "PointCloud2 fields"): x y z
// (float32/64) required; intensity, else reflectivity; time from the first present of
// offset_time (uint32 ns since stamp), timestamp (float64 ns, absolute: the Livox driver's),
// t (integer: ns since stamp; float: s since stamp), time (s since stamp), curvature (FAST-LIO:
// ms since stamp); tag optional. *time_rule says which field gave time ("" = none). Throws
// formats::RosDecodeError for a missing x/y/z/intensity or a COUNT other than 1.
LidarFrame FrameFromPointCloud2(const formats::PointCloud2Msg& m, std::string* time_rule);

// Livox tag noise level to drop: 0 none, 1 high-confidence noise, 2 also moderate, 3 also low.
// Bits 0-1 rate the point's spatial position, bits 2-3 its intensity (01 high, 10 moderate,
// 11 low confidence that it is noise; 11 is reserved for intensity and never dropped).
int NoiseLevelFromName(const std::string& name);
bool IsLivoxNoise(uint8_t tag, int level);
// Removes noise points in place; returns how many were dropped.
size_t DropNoise(LidarFrame* f, int level);

}  // namespace hm::importer
