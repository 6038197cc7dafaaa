// ROS 1 message bodies decoded from their serialized bytes (the ROS 1 serialization rules:
// little-endian scalars packed without padding, string = uint32 length + bytes, variable array =
// uint32 count + elements, fixed array = elements only, time = uint32 sec + uint32 nsec). Only
// the messages that `hybridmap import` reads. No ROS library is involved: the bytes come from
// the bag container (formats/ros1_bag.h) and the layouts are written from the .msg definitions.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace hm::formats {

// The md5sum ROS computes over a message definition (comments and whitespace stripped, nested
// types replaced by their own md5). Derived with genmsg.compute_md5 (python3-genmsg, used by
// python3-genpy) from Debian's ros-sensor-msgs / ros-std-msgs .msg files and from the
// livox_ros_driver2 CustomMsg.msg + CustomPoint.msg layout; the sensor_msgs values equal the
// MD5Sum traits in libsensor-msgs-dev's headers (/usr/include/sensor_msgs/*.h).
inline constexpr const char* kMd5LivoxCustomMsg = "e4d6829bdfe657cb6c21a746c86b21a6";
inline constexpr const char* kMd5PointCloud2 = "1158d486dd51d683ce2f1be655c3c181";
inline constexpr const char* kMd5Imu = "6a62c6daae103f4ff57a132d6f95cec2";
inline constexpr const char* kMd5CompressedImage = "8f7a12909da2c9d3332d540a0977563f";
inline constexpr const char* kMd5Image = "060021388200f6f0f447d0fcd9c64743";
inline constexpr const char* kMd5JointState = "3066dcd76a6cfaef579bd0f34173e9fd";
inline constexpr const char* kMd5Float64 = "fdb28210bfa9d7c91146260178d9a584";
inline constexpr const char* kMd5Float32 = "73fcbf46b49191e672908e50842a83d4";
inline constexpr const char* kMd5PoseStamped = "d3812c3cbc69362b77dc0b19b345f8f5";

// The md5 a known type must carry ("" for a type this decoder does not know). livox_ros_driver
// (v1) and livox_ros_driver2 share the CustomMsg layout and md5.
std::string RosKnownMd5(const std::string& datatype);

// A body shorter than its layout, or a length field that runs past the end.
class RosDecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RosTime {
  uint32_t sec = 0, nsec = 0;
  int64_t Ns() const { return int64_t(sec) * 1000000000LL + nsec; }
  double Seconds() const { return double(sec) + 1e-9 * double(nsec); }
};

struct RosHeader {
  uint32_t seq = 0;
  RosTime stamp;
  std::string frame_id;
};

// livox_ros_driver2/CustomMsg with its CustomPoint array (19 bytes a point).
struct LivoxPoint {
  uint32_t offset_time = 0;   // [ns] since timebase
  float x = 0, y = 0, z = 0;  // [m]
  uint8_t reflectivity = 0, tag = 0, line = 0;
};
struct LivoxCustomMsg {
  RosHeader header;
  uint64_t timebase = 0;  // [ns] time of the first point
  uint32_t point_num = 0;
  uint8_t lidar_id = 0;
  std::vector<LivoxPoint> points;
};

// sensor_msgs/PointField datatypes.
enum class RosPointType : uint8_t {
  kInt8 = 1,
  kUInt8 = 2,
  kInt16 = 3,
  kUInt16 = 4,
  kInt32 = 5,
  kUInt32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};
struct RosPointField {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 0;
};
struct PointCloud2Msg {
  RosHeader header;
  uint32_t height = 0, width = 0;
  std::vector<RosPointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0, row_step = 0;
  // The point bytes, a view into the buffer given to DecodePointCloud2 (valid while it lives).
  const uint8_t* data = nullptr;
  size_t data_size = 0;
  bool is_dense = false;
};
// Size in bytes of a PointField datatype; 0 for an unknown code.
int RosPointTypeSize(uint8_t datatype);
// One value of field f of point i (row-major over height × width); checks bounds.
double PointCloud2Value(const PointCloud2Msg& m, const RosPointField& f, size_t i);

struct ImuMsg {
  RosHeader header;
  double orientation[4] = {0, 0, 0, 1};       // x y z w
  double angular_velocity[3] = {0, 0, 0};     // [rad/s]
  double linear_acceleration[3] = {0, 0, 0};  // [m/s²] by the message's contract; Mid-360: g
};

struct CompressedImageMsg {
  RosHeader header;
  std::string format;  // "jpeg", "png", "bgr8; jpeg compressed bgr8", ...
  std::vector<uint8_t> data;
};

struct ImageMsg {
  RosHeader header;
  uint32_t height = 0, width = 0;
  std::string encoding;  // rgb8, bgr8, mono8, ...
  bool is_bigendian = false;
  uint32_t step = 0;  // bytes per row
  std::vector<uint8_t> data;
};

struct JointStateMsg {
  RosHeader header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

// geometry_msgs/PoseStamped: a pose in header.frame_id (import: the robot's believed pose at a
// station, map_from_base).
struct PoseStampedMsg {
  RosHeader header;
  double position[3] = {0, 0, 0};        // [m]
  double orientation[4] = {0, 0, 0, 1};  // quaternion x y z w
};

// The wire format of a body: ROS 1 serialization, or CDR little-endian as ROS 2 bags store it
// (rmw's default; docs/import.md "ROS 2").
enum class RosWire : uint8_t { kRos1, kCdr };

// Decoders; each throws RosDecodeError naming the field where the bytes ran out, or trailing
// bytes left over (a layout that is not the one the md5 promised). The same structs for both
// wires; from CDR header.seq stays 0.
LivoxCustomMsg DecodeLivoxCustomMsg(const uint8_t* data, size_t size,
                                    RosWire wire = RosWire::kRos1);
PointCloud2Msg DecodePointCloud2(const uint8_t* data, size_t size, RosWire wire = RosWire::kRos1);
ImuMsg DecodeImu(const uint8_t* data, size_t size, RosWire wire = RosWire::kRos1);
CompressedImageMsg DecodeCompressedImage(const uint8_t* data, size_t size,
                                         RosWire wire = RosWire::kRos1);
ImageMsg DecodeImage(const uint8_t* data, size_t size, RosWire wire = RosWire::kRos1);
JointStateMsg DecodeJointState(const uint8_t* data, size_t size, RosWire wire = RosWire::kRos1);
PoseStampedMsg DecodePoseStamped(const uint8_t* data, size_t size, RosWire wire = RosWire::kRos1);
// std_msgs/Float64 or Float32 (by datatype) as double.
double DecodeStdFloat(const std::string& datatype, const uint8_t* data, size_t size,
                      RosWire wire = RosWire::kRos1);

}  // namespace hm::formats
