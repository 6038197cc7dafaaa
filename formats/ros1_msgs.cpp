#include "formats/ros1_msgs.h"

#include <algorithm>
#include <cstring>
#include <map>

#include "formats/binary_io.h"

namespace hm::formats {
namespace {

// A bounds-checked cursor over a serialized message: ROS 1 (packed) or CDR (ROS 2: a 4-byte
// encapsulation header, then every primitive aligned to its size from the header's end,
// strings with their NUL counted, header without seq and with int32 sec).
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n, RosWire wire) : p_(p), n_(n), cdr_(wire == RosWire::kCdr) {
    if (cdr_) {
      Need(4, "CDR encapsulation header");
      if (p[0] != 0 || (p[1] != 1 && p[1] != 0)) {
        throw RosDecodeError("CDR encapsulation " + std::to_string(p[0]) + " " +
                             std::to_string(p[1]) + " is not CDR (0 0 / 0 1)");
      }
      if (p[1] == 0) throw RosDecodeError("big-endian CDR is not supported (only CDR_LE)");
      pos_ = origin_ = 4;
    }
  }
  bool cdr() const { return cdr_; }

  // CDR: skips the padding before a primitive of `size` bytes.
  void Align(size_t size) {
    if (!cdr_ || size <= 1) return;
    const size_t mis = (pos_ - origin_) % size;
    if (mis) pos_ = std::min(n_, pos_ + size - mis);
  }
  template <typename T>
  T Get(const char* field) {
    Align(sizeof(T));
    Need(sizeof(T), field);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  const uint8_t* Bytes(size_t len, const char* field) {
    Need(len, field);
    const uint8_t* q = p_ + pos_;
    pos_ += len;
    return q;
  }
  std::string String(const char* field) {
    const uint32_t len = Get<uint32_t>(field);
    const uint8_t* q = Bytes(len, field);
    if (cdr_) {  // the length counts the terminating NUL
      if (len == 0 || q[len - 1] != 0) {
        throw RosDecodeError(std::string("field '") + field + "': CDR string without its NUL");
      }
      return std::string(reinterpret_cast<const char*>(q), len - 1);
    }
    return std::string(reinterpret_cast<const char*>(q), len);
  }
  // Length of a variable array whose elements take at least elem_size bytes each.
  uint32_t Count(size_t elem_size, const char* field) {
    const uint32_t n = Get<uint32_t>(field);
    if (elem_size > 0 && size_t(n) * elem_size > n_ - pos_) {
      throw RosDecodeError(std::string("field '") + field + "': array of " + std::to_string(n) +
                           " elements runs past the end of the message (" + std::to_string(n_) +
                           " bytes)");
    }
    return n;
  }
  std::vector<uint8_t> ByteArray(const char* field) {
    const uint32_t n = Count(1, field);
    const uint8_t* q = Bytes(n, field);
    return std::vector<uint8_t>(q, q + n);
  }
  std::vector<double> Float64Array(const char* field) {
    const uint32_t n = Count(8, field);
    if (n) Align(8);
    std::vector<double> v(n);
    if (n) std::memcpy(v.data(), Bytes(8 * size_t(n), field), 8 * size_t(n));
    return v;
  }
  RosTime Time(const char* field) {
    RosTime t;
    t.sec = Get<uint32_t>(field);
    t.nsec = Get<uint32_t>(field);
    return t;
  }
  RosHeader Header() {
    RosHeader h;
    if (cdr_) {  // builtin_interfaces/Time: int32 sec, uint32 nanosec; no seq
      const int32_t sec = Get<int32_t>("header.stamp.sec");
      if (sec < 0) throw RosDecodeError("header.stamp.sec " + std::to_string(sec) + " < 0");
      h.stamp.sec = uint32_t(sec);
      h.stamp.nsec = Get<uint32_t>("header.stamp.nanosec");
      h.frame_id = String("header.frame_id");
      return h;
    }
    h.seq = Get<uint32_t>("header.seq");
    h.stamp = Time("header.stamp");
    h.frame_id = String("header.frame_id");
    return h;
  }
  // Every byte must be consumed: leftovers mean a different layout under the same md5.
  void End(const char* type) const {
    // CDR writers may pad the message to a multiple of 4 bytes.
    const bool padding = cdr_ && n_ - pos_ < 4 && (n_ - origin_) % 4 == 0;
    if (pos_ != n_ && !padding) {
      throw RosDecodeError(std::string(type) + ": " + std::to_string(n_ - pos_) +
                           " bytes left after the last field (message of " + std::to_string(n_) +
                           " bytes)");
    }
  }

 private:
  void Need(size_t len, const char* field) const {
    if (len > n_ - pos_) {
      throw RosDecodeError(std::string("truncated at field '") + field + "' (byte " +
                           std::to_string(pos_) + " of " + std::to_string(n_) + ")");
    }
  }
  const uint8_t* p_;
  size_t n_;
  bool cdr_;
  size_t pos_ = 0, origin_ = 0;
};

}  // namespace

std::string RosKnownMd5(const std::string& datatype) {
  static const std::map<std::string, std::string> kMd5 = {
      {"livox_ros_driver2/CustomMsg", kMd5LivoxCustomMsg},
      {"livox_ros_driver/CustomMsg", kMd5LivoxCustomMsg},
      {"sensor_msgs/PointCloud2", kMd5PointCloud2},
      {"sensor_msgs/Imu", kMd5Imu},
      {"sensor_msgs/CompressedImage", kMd5CompressedImage},
      {"sensor_msgs/Image", kMd5Image},
      {"sensor_msgs/JointState", kMd5JointState},
      {"std_msgs/Float64", kMd5Float64},
      {"std_msgs/Float32", kMd5Float32},
      {"geometry_msgs/PoseStamped", kMd5PoseStamped}};
  auto it = kMd5.find(datatype);
  return it == kMd5.end() ? "" : it->second;
}

int RosPointTypeSize(uint8_t datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

double PointCloud2Value(const PointCloud2Msg& m, const RosPointField& f, size_t i) {
  const size_t row = i / m.width, col = i % m.width;
  const size_t at = row * m.row_step + col * m.point_step + f.offset;
  const int sz = RosPointTypeSize(f.datatype);
  if (sz == 0 || at + size_t(sz) > m.data_size) {
    throw RosDecodeError("PointCloud2: field '" + f.name + "' of point " + std::to_string(i) +
                         " lies outside data");
  }
  // PointField's datatypes 1..8 (INT8 ... FLOAT64) are ScalarType's order.
  const auto type = static_cast<ScalarType>(f.datatype - 1);
  return internal::LoadScalar(m.data + at, type, m.is_bigendian);
}

LivoxCustomMsg DecodeLivoxCustomMsg(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  LivoxCustomMsg m;
  m.header = c.Header();
  m.timebase = c.Get<uint64_t>("timebase");
  m.point_num = c.Get<uint32_t>("point_num");
  m.lidar_id = c.Get<uint8_t>("lidar_id");
  c.Bytes(3, "rsvd");
  constexpr size_t kPoint = 4 + 3 * 4 + 3;  // offset_time, x y z, reflectivity tag line
  if (c.cdr()) {  // each point's offset_time aligned to 4: one padding byte between points
    const uint32_t n = c.Count(kPoint, "points");
    m.points.resize(n);
    for (auto& q : m.points) {
      q.offset_time = c.Get<uint32_t>("points.offset_time");
      q.x = c.Get<float>("points.x");
      q.y = c.Get<float>("points.y");
      q.z = c.Get<float>("points.z");
      q.reflectivity = c.Get<uint8_t>("points.reflectivity");
      q.tag = c.Get<uint8_t>("points.tag");
      q.line = c.Get<uint8_t>("points.line");
    }
    c.End("livox_ros_driver2/CustomMsg");
    return m;
  }
  const uint32_t n = c.Count(kPoint, "points");
  const uint8_t* p = c.Bytes(kPoint * n, "points");
  m.points.resize(n);
  for (uint32_t i = 0; i < n; ++i, p += kPoint) {
    LivoxPoint& q = m.points[i];
    std::memcpy(&q.offset_time, p, 4);
    std::memcpy(&q.x, p + 4, 4);
    std::memcpy(&q.y, p + 8, 4);
    std::memcpy(&q.z, p + 12, 4);
    q.reflectivity = p[16];
    q.tag = p[17];
    q.line = p[18];
  }
  c.End("livox_ros_driver2/CustomMsg");
  return m;
}

PointCloud2Msg DecodePointCloud2(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  PointCloud2Msg m;
  m.header = c.Header();
  m.height = c.Get<uint32_t>("height");
  m.width = c.Get<uint32_t>("width");
  const uint32_t nf = c.Count(4 + 4 + 1 + 4, "fields");
  m.fields.resize(nf);
  for (auto& f : m.fields) {
    f.name = c.String("fields.name");
    f.offset = c.Get<uint32_t>("fields.offset");
    f.datatype = c.Get<uint8_t>("fields.datatype");
    f.count = c.Get<uint32_t>("fields.count");
  }
  m.is_bigendian = c.Get<uint8_t>("is_bigendian") != 0;
  m.point_step = c.Get<uint32_t>("point_step");
  m.row_step = c.Get<uint32_t>("row_step");
  const uint32_t nd = c.Count(1, "data");
  m.data = c.Bytes(nd, "data");
  m.data_size = nd;
  m.is_dense = c.Get<uint8_t>("is_dense") != 0;
  c.End("sensor_msgs/PointCloud2");
  if (size_t(m.height) * m.row_step > m.data_size ||
      (m.height > 0 && m.width > 0 && size_t(m.width) * m.point_step > m.row_step)) {
    throw RosDecodeError("sensor_msgs/PointCloud2: height " + std::to_string(m.height) +
                         " x width " + std::to_string(m.width) + " (point_step " +
                         std::to_string(m.point_step) + ", row_step " + std::to_string(m.row_step) +
                         ") does not fit " + std::to_string(m.data_size) + " data bytes");
  }
  for (const auto& f : m.fields) {
    const int sz = RosPointTypeSize(f.datatype);
    if (sz == 0 || f.offset + size_t(sz) * std::max<uint32_t>(f.count, 1) > m.point_step) {
      throw RosDecodeError("sensor_msgs/PointCloud2: field '" + f.name + "' (datatype " +
                           std::to_string(f.datatype) + ", offset " + std::to_string(f.offset) +
                           ") does not fit point_step " + std::to_string(m.point_step));
    }
  }
  return m;
}

ImuMsg DecodeImu(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  ImuMsg m;
  m.header = c.Header();
  for (double& v : m.orientation) v = c.Get<double>("orientation");
  c.Bytes(9 * 8, "orientation_covariance");
  for (double& v : m.angular_velocity) v = c.Get<double>("angular_velocity");
  c.Bytes(9 * 8, "angular_velocity_covariance");
  for (double& v : m.linear_acceleration) v = c.Get<double>("linear_acceleration");
  c.Bytes(9 * 8, "linear_acceleration_covariance");
  c.End("sensor_msgs/Imu");
  return m;
}

CompressedImageMsg DecodeCompressedImage(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  CompressedImageMsg m;
  m.header = c.Header();
  m.format = c.String("format");
  m.data = c.ByteArray("data");
  c.End("sensor_msgs/CompressedImage");
  return m;
}

ImageMsg DecodeImage(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  ImageMsg m;
  m.header = c.Header();
  m.height = c.Get<uint32_t>("height");
  m.width = c.Get<uint32_t>("width");
  m.encoding = c.String("encoding");
  m.is_bigendian = c.Get<uint8_t>("is_bigendian") != 0;
  m.step = c.Get<uint32_t>("step");
  m.data = c.ByteArray("data");
  c.End("sensor_msgs/Image");
  if (size_t(m.step) * m.height > m.data.size()) {
    throw RosDecodeError("sensor_msgs/Image: step " + std::to_string(m.step) + " x height " +
                         std::to_string(m.height) + " exceeds " + std::to_string(m.data.size()) +
                         " data bytes");
  }
  return m;
}

JointStateMsg DecodeJointState(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  JointStateMsg m;
  m.header = c.Header();
  const uint32_t n = c.Count(4, "name");
  m.name.resize(n);
  for (auto& s : m.name) s = c.String("name");
  m.position = c.Float64Array("position");
  m.velocity = c.Float64Array("velocity");
  m.effort = c.Float64Array("effort");
  c.End("sensor_msgs/JointState");
  return m;
}

PoseStampedMsg DecodePoseStamped(const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  PoseStampedMsg m;
  m.header = c.Header();
  for (double& v : m.position) v = c.Get<double>("pose.position");
  for (double& v : m.orientation) v = c.Get<double>("pose.orientation");
  c.End("geometry_msgs/PoseStamped");
  return m;
}

double DecodeStdFloat(const std::string& datatype, const uint8_t* data, size_t size, RosWire wire) {
  Cursor c(data, size, wire);
  double v = 0;
  if (datatype == "std_msgs/Float64") {
    v = c.Get<double>("data");
  } else if (datatype == "std_msgs/Float32") {
    v = c.Get<float>("data");
  } else {
    throw RosDecodeError("expected std_msgs/Float64 or std_msgs/Float32, not " + datatype);
  }
  c.End(datatype.c_str());
  return v;
}

}  // namespace hm::formats
