#include "formats/ros1_msgs_write.h"

#include <cstring>
#include <map>
#include <stdexcept>

namespace hm::formats {
namespace {

// Appends serialized fields to a byte buffer.
class Out {
 public:
  template <typename T>
  void Put(T v) {
    const size_t at = b_.size();
    b_.resize(at + sizeof(T));
    std::memcpy(b_.data() + at, &v, sizeof(T));
  }
  void Raw(const void* p, size_t n) {
    const auto* q = static_cast<const uint8_t*>(p);
    b_.insert(b_.end(), q, q + n);
  }
  void String(const std::string& s) {
    Put<uint32_t>(uint32_t(s.size()));
    Raw(s.data(), s.size());
  }
  void Bytes(const std::vector<uint8_t>& v) {
    Put<uint32_t>(uint32_t(v.size()));
    Raw(v.data(), v.size());
  }
  void Float64s(const std::vector<double>& v) {
    Put<uint32_t>(uint32_t(v.size()));
    Raw(v.data(), 8 * v.size());
  }
  void Header(const RosHeader& h) {
    Put<uint32_t>(h.seq);
    Put<uint32_t>(h.stamp.sec);
    Put<uint32_t>(h.stamp.nsec);
    String(h.frame_id);
  }
  void Reserve(size_t n) { b_.reserve(n); }
  std::vector<uint8_t> Take() { return std::move(b_); }

 private:
  std::vector<uint8_t> b_;
};

const char* const kHeader = "uint32 seq\ntime stamp\nstring frame_id\n";
const char* const kVector3 = "float64 x\nfloat64 y\nfloat64 z\n";
const char* const kQuaternion = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";

// A definition followed by its nested types.
std::string Full(const std::string& main,
                 const std::vector<std::pair<std::string, std::string>>& nested) {
  std::string s = main;
  for (const auto& [type, text] : nested) {
    s += "\n" + std::string(80, '=') + "\nMSG: " + type + "\n" + text;
  }
  return s;
}

std::map<std::string, RosMessageType> MakeTypes() {
  std::map<std::string, RosMessageType> t;
  auto add = [&](const std::string& type, const std::string& def) {
    t[type] = RosMessageType{type, RosKnownMd5(type), def};
  };
  add("livox_ros_driver2/CustomMsg",
      Full("std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\n"
           "uint8[3] rsvd\nCustomPoint[] points\n",
           {{"std_msgs/Header", kHeader},
            {"livox_ros_driver2/CustomPoint",
             "uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\n"
             "uint8 line\n"}}));
  add("sensor_msgs/PointCloud2",
      Full("std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n"
           "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
           {{"std_msgs/Header", kHeader},
            {"sensor_msgs/PointField",
             "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n"
             "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
             "string name\nuint32 offset\nuint8 datatype\nuint32 count\n"}}));
  add("sensor_msgs/Imu",
      Full("std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
           "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
           "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
           "float64[9] linear_acceleration_covariance\n",
           {{"std_msgs/Header", kHeader},
            {"geometry_msgs/Quaternion", kQuaternion},
            {"geometry_msgs/Vector3", kVector3}}));
  add("sensor_msgs/CompressedImage", Full("std_msgs/Header header\nstring format\nuint8[] data\n",
                                          {{"std_msgs/Header", kHeader}}));
  add("sensor_msgs/JointState",
      Full("std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
           "float64[] effort\n",
           {{"std_msgs/Header", kHeader}}));
  add("geometry_msgs/PoseStamped",
      Full("std_msgs/Header header\ngeometry_msgs/Pose pose\n",
           {{"std_msgs/Header", kHeader},
            {"geometry_msgs/Pose",
             "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"},
            {"geometry_msgs/Point", kVector3},
            {"geometry_msgs/Quaternion", kQuaternion}}));
  add("std_msgs/Float64", "float64 data\n");
  return t;
}

}  // namespace

const RosMessageType& RosMessageTypeOf(const std::string& datatype) {
  static const std::map<std::string, RosMessageType> kTypes = MakeTypes();
  auto it = kTypes.find(datatype);
  if (it == kTypes.end()) throw std::invalid_argument("no ROS 1 writer for type " + datatype);
  return it->second;
}

std::vector<uint8_t> EncodeLivoxCustomMsg(const LivoxCustomMsg& m) {
  Out o;
  o.Reserve(64 + 19 * m.points.size());
  o.Header(m.header);
  o.Put<uint64_t>(m.timebase);
  o.Put<uint32_t>(uint32_t(m.points.size()));
  o.Put<uint8_t>(m.lidar_id);
  const uint8_t rsvd[3] = {0, 0, 0};
  o.Raw(rsvd, 3);
  o.Put<uint32_t>(uint32_t(m.points.size()));
  for (const auto& p : m.points) {
    o.Put<uint32_t>(p.offset_time);
    o.Put<float>(p.x);
    o.Put<float>(p.y);
    o.Put<float>(p.z);
    o.Put<uint8_t>(p.reflectivity);
    o.Put<uint8_t>(p.tag);
    o.Put<uint8_t>(p.line);
  }
  return o.Take();
}

std::vector<uint8_t> EncodePointCloud2(const PointCloud2Msg& m) {
  Out o;
  o.Reserve(128 + m.data_size);
  o.Header(m.header);
  o.Put<uint32_t>(m.height);
  o.Put<uint32_t>(m.width);
  o.Put<uint32_t>(uint32_t(m.fields.size()));
  for (const auto& f : m.fields) {
    o.String(f.name);
    o.Put<uint32_t>(f.offset);
    o.Put<uint8_t>(f.datatype);
    o.Put<uint32_t>(f.count);
  }
  o.Put<uint8_t>(m.is_bigendian ? 1 : 0);
  o.Put<uint32_t>(m.point_step);
  o.Put<uint32_t>(m.row_step);
  o.Put<uint32_t>(uint32_t(m.data_size));
  o.Raw(m.data, m.data_size);
  o.Put<uint8_t>(m.is_dense ? 1 : 0);
  return o.Take();
}

std::vector<uint8_t> EncodeImu(const ImuMsg& m) {
  Out o;
  o.Header(m.header);
  const double zeros[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  o.Raw(m.orientation, sizeof(m.orientation));
  o.Raw(zeros, sizeof(zeros));
  o.Raw(m.angular_velocity, sizeof(m.angular_velocity));
  o.Raw(zeros, sizeof(zeros));
  o.Raw(m.linear_acceleration, sizeof(m.linear_acceleration));
  o.Raw(zeros, sizeof(zeros));
  return o.Take();
}

std::vector<uint8_t> EncodeCompressedImage(const CompressedImageMsg& m) {
  Out o;
  o.Reserve(64 + m.data.size());
  o.Header(m.header);
  o.String(m.format);
  o.Bytes(m.data);
  return o.Take();
}

std::vector<uint8_t> EncodeJointState(const JointStateMsg& m) {
  Out o;
  o.Header(m.header);
  o.Put<uint32_t>(uint32_t(m.name.size()));
  for (const auto& s : m.name) o.String(s);
  o.Float64s(m.position);
  o.Float64s(m.velocity);
  o.Float64s(m.effort);
  return o.Take();
}

std::vector<uint8_t> EncodePoseStamped(const PoseStampedMsg& m) {
  Out o;
  o.Header(m.header);
  o.Raw(m.position, sizeof(m.position));
  o.Raw(m.orientation, sizeof(m.orientation));
  return o.Take();
}

std::vector<uint8_t> EncodeFloat64(double value) {
  Out o;
  o.Put<double>(value);
  return o.Take();
}

}  // namespace hm::formats
