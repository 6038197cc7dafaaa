#include "sim/session_bags.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"
#include "formats/pcd.h"
#include "formats/ros1_bag_writer.h"
#include "formats/yaml_util.h"

namespace hm::sim {
namespace {

namespace fs = std::filesystem;
using formats::Ros1BagWriter;

// Topics as livox_ros_driver2 and a typical gimbal / camera driver publish them.
const char* const kLidarTopic = "/livox/lidar";
const char* const kImuTopic = "/livox/imu";
const char* const kCameraTopic = "/camera/image/compressed";
const char* const kExposureTopic = "/camera/exposure";
const char* const kJointTopic = "/gimbal/joint_states";
const char* const kPoseTopic = "/robot/pose";
// The encoders' publishing interval, and the LiDAR message interval of a station [ns].
const int64_t kJointStepNs = 20000000;
const int64_t kStationFrameNs = 100000000;

// "1797062400.100000000" → ns, exactly (the CSVs write stamps with 9 decimals).
int64_t StampNs(const std::string& text, const std::string& file) {
  const size_t dot = text.find('.');
  long long sec = 0;
  std::string frac = dot == std::string::npos ? "" : text.substr(dot + 1);
  if (!formats::ParseInt64(text.substr(0, dot), &sec) || sec < 0 || frac.size() > 9 ||
      frac.find_first_not_of("0123456789") != std::string::npos) {
    throw formats::FormatError(file, 0, "stamp '" + text + "' is not seconds with ≤ 9 decimals");
  }
  frac.resize(9, '0');
  return sec * 1000000000LL + std::stoll(frac);
}

formats::RosHeader Header(int64_t ns, const std::string& frame, uint32_t seq) {
  formats::RosHeader h;
  h.seq = seq;
  h.stamp.sec = uint32_t(ns / 1000000000);
  h.stamp.nsec = uint32_t(ns % 1000000000);
  h.frame_id = frame;
  return h;
}

const formats::RosMessageType& Type(const char* datatype) {
  return formats::RosMessageTypeOf(datatype);
}

double Cell(const formats::CsvTable& t, size_t row, const char* col) {
  double v = 0;
  const int c = t.Column(col);
  if (c < 0 || !formats::ParseDouble(t.rows[row][size_t(c)], &v)) {
    throw formats::FormatError(t.path, t.lines[row], std::string("bad or missing ") + col);
  }
  return v;
}
const std::string& Text(const formats::CsvTable& t, size_t row, const char* col) {
  const int c = t.Column(col);
  if (c < 0) throw formats::FormatError(t.path, 0, std::string("no column ") + col);
  return t.rows[row][size_t(c)];
}

// Points of a cloud with their times [ns] (stamp_ns + t) as one LiDAR message.
class LidarMessages {
 public:
  explicit LidarMessages(std::string type) : type_(std::move(type)) {}
  const formats::RosMessageType& RosType() const {
    return Type(type_ == "custom" ? "livox_ros_driver2/CustomMsg" : "sensor_msgs/PointCloud2");
  }
  // Points [a, b) of c, stamped stamp_ns; t_ns[i]: absolute time of point i.
  std::vector<uint8_t> Encode(const formats::PointCloud& c, const std::vector<int64_t>& t_ns,
                              size_t a, size_t b, int64_t stamp_ns, uint32_t seq) const {
    const formats::ScalarField* in = c.Find("intensity");
    if (type_ == "custom") {
      formats::LivoxCustomMsg m;
      m.header = Header(stamp_ns, "livox_frame", seq);
      int64_t base = stamp_ns;
      for (size_t i = a; i < b; ++i) base = std::min(base, t_ns[i]);
      m.timebase = uint64_t(base);
      m.points.resize(b - a);
      for (size_t i = a; i < b; ++i) {
        formats::LivoxPoint& p = m.points[i - a];
        p.offset_time = uint32_t(t_ns[i] - base);
        p.x = float(c.xyz[i].x()), p.y = float(c.xyz[i].y()), p.z = float(c.xyz[i].z());
        p.reflectivity = uint8_t(std::clamp(std::lround(in ? in->values[i] : 0), 0L, 255L));
      }
      return formats::EncodeLivoxCustomMsg(m);
    }
    // livox_ros_driver2's PointCloud2: x y z intensity (float32) tag line (uint8) timestamp
    // (float64, absolute ns: 256 ns steps at today's epoch).
    formats::PointCloud2Msg m;
    m.header = Header(stamp_ns, "livox_frame", seq);
    m.height = 1;
    m.width = uint32_t(b - a);
    m.fields = {{"x", 0, 7, 1},          {"y", 4, 7, 1},    {"z", 8, 7, 1},
                {"intensity", 12, 7, 1}, {"tag", 16, 2, 1}, {"line", 17, 2, 1},
                {"timestamp", 18, 8, 1}};
    m.point_step = 26;
    m.row_step = m.point_step * m.width;
    m.is_dense = true;
    std::vector<uint8_t> data(size_t(m.row_step), 0);
    for (size_t i = a; i < b; ++i) {
      uint8_t* p = data.data() + (i - a) * m.point_step;
      const float v[4] = {float(c.xyz[i].x()), float(c.xyz[i].y()), float(c.xyz[i].z()),
                          float(in ? in->values[i] : 0)};
      const double ts = double(t_ns[i]);
      std::memcpy(p, v, 16);
      std::memcpy(p + 18, &ts, 8);
    }
    m.data = data.data();
    m.data_size = data.size();
    return formats::EncodePointCloud2(m);
  }

 private:
  std::string type_;
};

// Absolute point times [ns]: stamp + the cloud's t (float32 seconds) rounded to the ns.
std::vector<int64_t> PointTimes(const formats::PointCloud& c, int64_t stamp_ns,
                                const std::string& file) {
  const formats::ScalarField* t = c.Find("t");
  if (!t) throw formats::FormatError(file, 0, "no field 't': a bag frame needs per-point time");
  std::vector<int64_t> ns(c.size());
  for (size_t i = 0; i < c.size(); ++i) ns[i] = stamp_ns + std::llround(t->values[i] * 1e9);
  return ns;
}

void WriteImage(Ros1BagWriter* bag, const std::string& path, int64_t ns, double exposure_us,
                uint32_t seq, long long* messages) {
  formats::CompressedImageMsg m;
  m.header = Header(ns, "camera", seq);
  const std::string bytes = formats::ReadFile(path);
  m.format = path.size() > 4 && path.substr(path.size() - 4) == ".png" ? "png" : "jpeg";
  m.data.assign(bytes.begin(), bytes.end());
  bag->Write(kExposureTopic, Type("std_msgs/Float64"), ns, formats::EncodeFloat64(exposure_us));
  bag->Write(kCameraTopic, Type("sensor_msgs/CompressedImage"), ns,
             formats::EncodeCompressedImage(m));
  *messages += 2;
}

long long WriteRun(const fs::path& s, const std::string& out, const LidarMessages& lidar) {
  Ros1BagWriter bag(out, "none");
  long long n = 0;
  const formats::CsvTable frames = formats::ReadCsv((s / "lidar/frames.csv").string());
  for (size_t i = 0; i < frames.rows.size(); ++i) {
    const std::string file = (s / "lidar/frames" / Text(frames, i, "file")).string();
    const int64_t stamp = StampNs(Text(frames, i, "stamp"), frames.path);
    const formats::PointCloud c = formats::ReadPcd(file);
    bag.Write(kLidarTopic, lidar.RosType(), stamp,
              lidar.Encode(c, PointTimes(c, stamp, file), 0, c.size(), stamp, uint32_t(i)));
    ++n;
  }
  const formats::CsvTable imu = formats::ReadCsv((s / "imu.csv").string());
  for (size_t i = 0; i < imu.rows.size(); ++i) {
    formats::ImuMsg m;
    const int64_t stamp = StampNs(Text(imu, i, "stamp"), imu.path);
    m.header = Header(stamp, "livox_frame", uint32_t(i));
    const char* cols[6] = {"gx", "gy", "gz", "ax", "ay", "az"};
    for (int k = 0; k < 3; ++k) m.angular_velocity[k] = Cell(imu, i, cols[k]);
    for (int k = 0; k < 3; ++k) m.linear_acceleration[k] = Cell(imu, i, cols[3 + k]);
    bag.Write(kImuTopic, Type("sensor_msgs/Imu"), stamp, formats::EncodeImu(m));
    ++n;
  }
  if (fs::exists(s / "camera/images.csv")) {
    const formats::CsvTable im = formats::ReadCsv((s / "camera/images.csv").string());
    for (size_t i = 0; i < im.rows.size(); ++i) {
      WriteImage(&bag, (s / "camera" / Text(im, i, "file")).string(),
                 StampNs(Text(im, i, "stamp"), im.path), Cell(im, i, "exposure_us"), uint32_t(i),
                 &n);
    }
  }
  bag.Close();
  return n;
}

// The gimbal's encoder readings: constant during a state, a straight move in between.
struct StateSpan {
  int64_t start, end;  // [ns]
  double pitch, yaw;   // [rad]
};
void WriteJoints(Ros1BagWriter* bag, const std::vector<StateSpan>& st, long long* n) {
  uint32_t seq = 0;
  auto put = [&](int64_t ns, double pitch, double yaw) {
    formats::JointStateMsg m;
    m.header = Header(ns, "gimbal", seq++);
    m.name = {"yaw", "pitch"};
    m.position = {yaw, pitch};
    bag->Write(kJointTopic, Type("sensor_msgs/JointState"), ns, formats::EncodeJointState(m));
    ++*n;
  };
  for (size_t j = 0; j < st.size(); ++j) {
    for (int64_t t = st[j].start; t < st[j].end; t += kJointStepNs) put(t, st[j].pitch, st[j].yaw);
    put(st[j].end, st[j].pitch, st[j].yaw);
    if (j + 1 == st.size()) break;
    const double gap = double(st[j + 1].start - st[j].end);
    for (int64_t t = st[j].end + kJointStepNs; t < st[j + 1].start; t += kJointStepNs) {
      const double f = double(t - st[j].end) / gap;
      put(t, st[j].pitch + f * (st[j + 1].pitch - st[j].pitch),
          st[j].yaw + f * (st[j + 1].yaw - st[j].yaw));
    }
  }
}

// Returns the smallest angle step [deg] of the moves between states (for the tolerance).
double WriteStation(const fs::path& sdir, const std::string& out, const LidarMessages& lidar,
                    long long* n, double* shortest_state_s) {
  Ros1BagWriter bag(out, "none");
  const formats::CsvTable scans = formats::ReadCsv((sdir / "scans.csv").string());
  std::vector<StateSpan> spans;
  double min_step_deg = 1e9;
  uint32_t seq = 0;
  for (size_t i = 0; i < scans.rows.size(); ++i) {
    StateSpan sp{StampNs(Text(scans, i, "stamp_start"), scans.path),
                 StampNs(Text(scans, i, "stamp_end"), scans.path),
                 Cell(scans, i, "pitch_deg") * M_PI / 180, Cell(scans, i, "yaw_deg") * M_PI / 180};
    *shortest_state_s = std::min(*shortest_state_s, double(sp.end - sp.start) * 1e-9);
    if (!spans.empty()) {
      const StateSpan& p = spans.back();
      const double move = std::max(std::abs(sp.pitch - p.pitch), std::abs(sp.yaw - p.yaw));
      const double steps = std::max(1.0, double(sp.start - p.end) / double(kJointStepNs));
      const double step_deg = move * 180 / M_PI / steps;
      // import tells states from moves by a tolerance of at least 0.001 deg (4 x below a step).
      if (step_deg < 0.004 || sp.start <= p.end) {
        throw std::invalid_argument(scans.path + ": states " + std::to_string(i - 1) + " and " +
                                    std::to_string(i) +
                                    " overlap or move less than 0.004 deg per encoder sample; a "
                                    "bag cannot separate them");
      }
      min_step_deg = std::min(min_step_deg, step_deg);
    }
    spans.push_back(sp);
    const std::string file = (sdir / "scans" / Text(scans, i, "file")).string();
    const formats::PointCloud c = formats::ReadPcd(file);
    const std::vector<int64_t> t = PointTimes(c, sp.start, file);
    for (size_t a = 0; a < c.size();) {
      const int64_t stamp = sp.start + (t[a] - sp.start) / kStationFrameNs * kStationFrameNs;
      size_t b = a;
      while (b < c.size() && t[b] >= stamp && t[b] < stamp + kStationFrameNs) ++b;
      bag.Write(kLidarTopic, lidar.RosType(), stamp, lidar.Encode(c, t, a, b, stamp, seq++));
      ++*n;
      a = b;
    }
  }
  if (spans.empty()) throw std::invalid_argument(scans.path + ": no gimbal state");
  WriteJoints(&bag, spans, n);
  if (fs::exists(sdir / "station.yaml")) {
    const std::string f = (sdir / "station.yaml").string();
    const Eigen::Isometry3d T =
        formats::YamlRigid(formats::LoadYamlFile(f)["map_from_base"], f, "map_from_base");
    formats::PoseStampedMsg m;
    m.header = Header(spans.front().start, "map", 0);
    const Eigen::Quaterniond q(T.linear());
    for (int k = 0; k < 3; ++k) m.position[k] = T.translation()[k];
    m.orientation[0] = q.x(), m.orientation[1] = q.y(), m.orientation[2] = q.z();
    m.orientation[3] = q.w();
    bag.Write(kPoseTopic, Type("geometry_msgs/PoseStamped"), spans.front().start,
              formats::EncodePoseStamped(m));
    ++*n;
  }
  if (fs::exists(sdir / "images.csv")) {
    const formats::CsvTable im = formats::ReadCsv((sdir / "images.csv").string());
    for (size_t j = 0; j < spans.size(); ++j) {
      std::vector<size_t> rows;
      for (size_t i = 0; i < im.rows.size(); ++i) {
        if (std::lround(Cell(im, i, "state")) == long(j)) rows.push_back(i);
      }
      // The bracket spread over the state (the images carry no stamps in the folder).
      for (size_t k = 0; k < rows.size(); ++k) {
        const int64_t ns = spans[j].start + (spans[j].end - spans[j].start) * int64_t(k + 1) /
                                                int64_t(rows.size() + 1);
        WriteImage(&bag, (sdir / "images" / Text(im, rows[k], "file")).string(), ns,
                   Cell(im, rows[k], "exposure_us"), seq++, n);
      }
    }
  }
  bag.Close();
  return min_step_deg;
}

}  // namespace

BagExportSummary WriteSessionBags(const std::string& session_dir, const std::string& bag_dir,
                                  const std::string& lidar_type,
                                  const std::function<void(const std::string&)>& progress) {
  if (lidar_type != "custom" && lidar_type != "pointcloud2") {
    throw std::invalid_argument("--bag-lidar '" + lidar_type + "': custom or pointcloud2");
  }
  const fs::path s(session_dir), out(bag_dir);
  const LidarMessages lidar(lidar_type);
  BagExportSummary sum;
  sum.messages += WriteRun(s, (out / "run.bag").string(), lidar);
  ++sum.bags;
  progress("bag: run.bag, " + std::to_string(sum.messages) + " messages");
  double min_step_deg = 1e9, shortest_s = 1e9;
  std::vector<std::string> sids;
  if (fs::exists(s / "stations")) {
    for (const auto& e : fs::directory_iterator(s / "stations")) {
      if (e.is_directory()) sids.push_back(e.path().filename().string());
    }
  }
  std::sort(sids.begin(), sids.end());
  for (const auto& sid : sids) {
    long long n = 0;
    min_step_deg = std::min(min_step_deg, WriteStation(s / "stations" / sid,
                                                       (out / ("station_" + sid + ".bag")).string(),
                                                       lidar, &n, &shortest_s));
    sum.messages += n;
    ++sum.bags;
    progress("bag: station_" + sid + ".bag, " + std::to_string(n) + " messages");
  }
  formats::WriteFileAtomic((out / "rig.yaml").string(),
                           formats::ReadFile((s / "session.yaml").string()));
  // The import options these bags need: topics, and gimbal thresholds below the bags' own
  // state lengths and move steps (so that every state, and no move, is found).
  YAML::Node imp;
  imp["lidar_topic"] = kLidarTopic;
  imp["imu_topic"] = kImuTopic;
  const bool camera = fs::exists(s / "camera/images.csv") &&
                      !formats::ReadCsv((s / "camera/images.csv").string()).rows.empty();
  imp["camera_topic"] = camera ? kCameraTopic : "";
  imp["exposure_topic"] = camera ? kExposureTopic : "";
  imp["joint_topic"] = kJointTopic;
  imp["yaw_joint"] = "yaw";
  imp["pitch_joint"] = "pitch";
  imp["pose_topic"] = kPoseTopic;
  if (!sids.empty()) {
    // Rounded down to the ms / millidegree (a readable file; still below the bags' own).
    imp["gimbal_tolerance_deg"] =
        formats::FormatFixed(std::floor(1000 * std::min(0.05, min_step_deg / 4)) / 1000, 3);
    imp["gimbal_min_state_s"] = formats::FormatFixed(std::floor(900 * shortest_s) / 1000, 3);
  }
  YAML::Node doc;
  doc["import"] = imp;
  formats::WriteFileAtomic((out / "import.yaml").string(),
                           "# written by hybridmap simulate --bag: hybridmap import --bag run.bag "
                           "--station SID=station_SID.bag ... --rig rig.yaml --config "
                           "import.yaml --out SESSION\n" +
                               formats::YamlToString(doc));
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() == ".bag") sum.bytes += (long long)fs::file_size(e.path());
  }
  return sum;
}

void WriteBagFolder(const std::string& session_dir, const std::string& dest,
                    const std::string& lidar_type,
                    const std::function<void(const std::string&)>& progress) {
  const fs::path d(dest);
  const fs::path tmp =
      d.parent_path() / (d.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    const BagExportSummary b = WriteSessionBags(session_dir, tmp.string(), lidar_type, progress);
    if (fs::exists(d)) fs::remove(d);  // an empty folder
    fs::rename(tmp, d);
    progress(std::to_string(b.bags) + " bags, " + std::to_string(b.messages) + " messages, " +
             formats::FormatFixed(double(b.bytes) / 1e6, 1) + " MB -> " + dest);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace hm::sim
