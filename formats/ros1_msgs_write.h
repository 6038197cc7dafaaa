// ROS 1 message bodies serialized from our structs (formats/ros1_msgs.h; the same rules:
// little-endian scalars packed without padding, string and variable array = uint32 length +
// elements, fixed array = elements only, time = uint32 sec + uint32 nsec), and each type's
// definition text as a bag's connection header carries it ("message_definition": the type's
// fields, then every nested type after a line of 80 '=' and "MSG: <type>"), so that any bag
// reader (python3-rosbag included) can decode the messages without the .msg files. The texts
// are the Debian ros-*-msgs / livox_ros_driver2 definitions without comments; their md5 is the
// one formats/ros1_msgs.h checks on import.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "formats/ros1_msgs.h"

namespace hm::formats {

struct RosMessageType {
  std::string datatype;    // e.g. "sensor_msgs/Imu"
  std::string md5sum;      // of the definition [32 hex digits]
  std::string definition;  // full text with the nested types
};

// The type of a datatype this project writes (the types of RosKnownMd5 apart from the
// livox_ros_driver v1 alias). Throws std::invalid_argument for another one.
const RosMessageType& RosMessageTypeOf(const std::string& datatype);

std::vector<uint8_t> EncodeLivoxCustomMsg(const LivoxCustomMsg& m);  // point_num = points.size()
// data / data_size of m are the point bytes (point_step × width × height).
std::vector<uint8_t> EncodePointCloud2(const PointCloud2Msg& m);
// The covariances are written as zeros (unknown), orientation as given.
std::vector<uint8_t> EncodeImu(const ImuMsg& m);
std::vector<uint8_t> EncodeCompressedImage(const CompressedImageMsg& m);
std::vector<uint8_t> EncodeJointState(const JointStateMsg& m);
std::vector<uint8_t> EncodePoseStamped(const PoseStampedMsg& m);
std::vector<uint8_t> EncodeFloat64(double value);

}  // namespace hm::formats
