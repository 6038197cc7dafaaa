// Walking the bags: the mobile run → lidar/, imu.csv, camera/; each station bag → its gimbal
// states, scans/ and images/. Everything is written under a hidden sibling of --out and
// renamed onto it at the end.
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"
#include "stages/common/logging.h"
#include "stages/common/stage.h"
#include "stages/import/gimbal_states.h"
#include "stages/import/import.h"
#include "stages/import/session_writer.h"

namespace hm::importer {
namespace fs = std::filesystem;
using formats::FormatError;
using formats::RosBagMessage;

namespace {

const std::vector<std::string> kLidarTypes = {
    "livox_ros_driver2/CustomMsg", "livox_ros_driver/CustomMsg", "sensor_msgs/PointCloud2"};
const std::vector<std::string> kCameraTypes = {"sensor_msgs/CompressedImage", "sensor_msgs/Image"};
const std::vector<std::string> kExposureTypes = {"std_msgs/Float64", "std_msgs/Float32"};

// One rounding from the exact ns (a double of the whole stamp in ns would round twice): the
// CSV's 9 decimals then read back to the stamp the recorder wrote.
double NsToSeconds(int64_t ns) { return double(ns / 1000000000) + double(ns % 1000000000) * 1e-9; }

std::string Numbered(const char* fmt, size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), fmt, i);
  return buf;
}

// Shared by the mobile run and the stations: the configured topics of one bag, their checks,
// message decoding with the bag, topic and index in every error.
class BagWalk {
 public:
  BagWalk(const std::string& path, const ImportOptions& opt, bool station, spdlog::logger* log)
      : bag_(formats::OpenRosBag(path)), opt_(opt), log_(log) {
    lidar_type_ = CheckTopic(*bag_, opt.lidar_topic, kLidarTypes, "lidar_topic");
    topics_ = {opt.lidar_topic};
    if (station) {
      CheckTopic(*bag_, opt.joint_topic, {"sensor_msgs/JointState"}, "joint_topic");
      topics_.push_back(opt.joint_topic);
      if (!opt.pose_topic.empty()) {
        CheckTopic(*bag_, opt.pose_topic, {"geometry_msgs/PoseStamped"}, "pose_topic");
        topics_.push_back(opt.pose_topic);
      }
    } else {
      CheckTopic(*bag_, opt.imu_topic, {"sensor_msgs/Imu"}, "imu_topic");
      topics_.push_back(opt.imu_topic);
    }
    if (!opt.camera_topic.empty()) {
      CheckTopic(*bag_, opt.camera_topic, kCameraTypes, "camera_topic");
      topics_.push_back(opt.camera_topic);
    }
    if (!opt.exposure_topic.empty()) {
      CheckTopic(*bag_, opt.exposure_topic, kExposureTypes, "exposure_topic");
      topics_.push_back(opt.exposure_topic);
    }
    noise_level_ = NoiseLevelFromName(opt.drop_noise);
  }
  const formats::RosBag& bag() const { return *bag_; }

  // Calls the handler of each message's topic; RosDecodeError becomes a FormatError that
  // names the bag, topic and message index.
  template <typename Fn>
  void Walk(Fn&& fn) {
    size_t total = 0;
    for (const auto& t : topics_) total += bag_->Find(t)->messages;
    Progress progress(log_, fs::path(bag_->path()).filename().string(), total);
    bag_->ForEach(topics_, [&](const RosBagMessage& m) {
      try {
        fn(m);
      } catch (const formats::RosDecodeError& e) {
        throw FormatError(bag_->path(), 0, MessageWhere(m) + ": " + e.what());
      }
      progress.Tick();
    });
    progress.Done();
  }

  LidarFrame Lidar(const RosBagMessage& m, size_t* dropped) {
    LidarFrame f;
    if (lidar_type_ == "sensor_msgs/PointCloud2") {
      std::string rule;
      f = FrameFromPointCloud2(formats::DecodePointCloud2(m.data, m.size, m.wire), &rule);
      if (rule != time_rule_) {
        log_->info(
            "{}: {}: per-point time from {}", bag_->path(), *m.topic,
            rule.empty() ? "no field (none of offset_time timestamp t time curvature)" : rule);
        time_rule_ = rule;
      }
    } else {
      f = FrameFromCustomMsg(formats::DecodeLivoxCustomMsg(m.data, m.size, m.wire));
    }
    lidar_order_.Next(bag_->path(), m, f.stamp_ns);
    *dropped += DropNoise(&f, noise_level_);
    return f;
  }

  // Exposure [µs] of an image received at bag_ns: the latest exposure message received at or
  // before it (both on the bag's receive clock, which every topic shares).
  double Exposure(int64_t bag_ns, const std::string& where) const {
    if (opt_.exposure_topic.empty()) return opt_.exposure_us;
    auto it = exposures_.upper_bound(bag_ns);
    if (it == exposures_.begin()) {
      throw FormatError(bag_->path(), 0,
                        where + ": no " + opt_.exposure_topic + " message at or before it");
    }
    return std::prev(it)->second * opt_.exposure_scale_us;
  }
  // Returns true when m was an exposure message (recorded).
  bool TakeExposure(const RosBagMessage& m) {
    if (opt_.exposure_topic.empty() || *m.topic != opt_.exposure_topic) return false;
    exposures_[m.bag_time_ns] = formats::DecodeStdFloat(*m.datatype, m.data, m.size, m.wire);
    return true;
  }

  StampOrder camera_order, other_order;

 private:
  std::unique_ptr<formats::RosBag> bag_;
  const ImportOptions& opt_;
  spdlog::logger* log_;
  std::string lidar_type_, time_rule_ = "(unset)";
  std::vector<std::string> topics_;
  int noise_level_ = 0;
  StampOrder lidar_order_;
  std::map<int64_t, double> exposures_;  // bag receive time [ns] → value
};

struct PendingImage {
  int64_t stamp_ns, bag_ns;  // header stamp, bag receive time (exposure lookup) [ns]
  std::string file, where;
};

void ImportRun(const std::string& path, const fs::path& root, const ImportOptions& opt,
               const formats::PcdEncoding enc, spdlog::logger* log, ImportResult* res) {
  BagWalk walk(path, opt, false, log);
  fs::create_directories(root / "lidar/frames");
  if (!opt.camera_topic.empty()) fs::create_directories(root / "camera");
  std::vector<formats::FrameRow> frames;
  std::vector<formats::ImuSample> imu;
  std::vector<PendingImage> images;
  walk.Walk([&](const RosBagMessage& m) {
    if (walk.TakeExposure(m)) return;
    if (*m.topic == opt.lidar_topic) {
      LidarFrame f = walk.Lidar(m, &res->dropped_noise);
      if (f.t_ns.empty()) {
        throw FormatError(path, 0,
                          MessageWhere(m) +
                              ": no per-point time field; a frame of "
                              "the mobile run needs one (docs/import.md)");
      }
      formats::PointCloud c = EmptyCloud(true);
      AppendPoints(f, f.stamp_ns, INT64_MIN, INT64_MAX, &c);
      const std::string file = Numbered("%06zu.pcd", frames.size());
      WritePayload((root / "lidar/frames" / file).string(), formats::EncodePcd(c, enc));
      frames.push_back({static_cast<long long>(frames.size()), NsToSeconds(f.stamp_ns), file, 0});
      res->points += c.size();
    } else if (*m.topic == opt.imu_topic) {
      formats::ImuMsg u = formats::DecodeImu(m.data, m.size, m.wire);
      walk.other_order.Next(path, m, u.header.stamp.Ns());
      formats::ImuSample s;
      s.stamp = u.header.stamp.Seconds();
      s.gyro = Eigen::Vector3d(u.angular_velocity);
      s.acc = Eigen::Vector3d(u.linear_acceleration);
      imu.push_back(s);
    } else {
      PendingImage p;
      std::string ext;
      const std::string bytes = ImageBytes(*m.datatype, m.data, m.size, m.wire, &p.stamp_ns, &ext);
      walk.camera_order.Next(path, m, p.stamp_ns);
      p.file = Numbered("%06zu.", images.size()) + ext;
      p.where = MessageWhere(m);
      p.bag_ns = m.bag_time_ns;
      WritePayload((root / "camera" / p.file).string(), bytes);
      images.push_back(p);
    }
  });
  std::vector<formats::ImageRow> rows;
  for (const auto& p : images) {
    rows.push_back({NsToSeconds(p.stamp_ns), p.file, walk.Exposure(p.bag_ns, p.where), 0});
  }
  formats::WriteFramesCsv((root / "lidar/frames.csv").string(), frames);
  formats::WriteImuCsv((root / "imu.csv").string(), imu);
  if (!opt.camera_topic.empty())
    formats::WriteImagesCsv((root / "camera/images.csv").string(), rows);
  res->frames = frames.size();
  res->imu_samples = imu.size();
  res->images = rows.size();
  res->bag_bytes += walk.bag().file_bytes();
}

void ImportStation(const std::string& sid, const std::string& path, const fs::path& root,
                   const ImportOptions& opt, const formats::PcdEncoding enc, spdlog::logger* log,
                   ImportResult* res) {
  BagWalk walk(path, opt, true, log);
  std::vector<LidarFrame> frames;
  std::vector<JointSample> joints;
  std::vector<int64_t> joint_ns;  // their header stamps, exact [ns]
  struct Img {
    int64_t stamp_ns, bag_ns;  // header stamp, bag receive time (exposure lookup) [ns]
    std::string bytes, ext, where;
  };
  std::vector<Img> images;
  formats::PoseStampedMsg pose;  // the last one of pose_topic
  bool have_pose = false;
  walk.Walk([&](const RosBagMessage& m) {
    if (walk.TakeExposure(m)) return;
    if (*m.topic == opt.lidar_topic) {
      frames.push_back(walk.Lidar(m, &res->dropped_noise));
    } else if (*m.topic == opt.joint_topic) {
      formats::JointStateMsg j = formats::DecodeJointState(m.data, m.size, m.wire);
      walk.other_order.Next(path, m, j.header.stamp.Ns());
      int iy = -1, ip = -1;
      std::string names;
      for (size_t k = 0; k < j.name.size(); ++k) {
        if (j.name[k] == opt.yaw_joint) iy = int(k);
        if (j.name[k] == opt.pitch_joint) ip = int(k);
        names += " '" + j.name[k] + "'";
      }
      if (iy < 0 || ip < 0 || j.position.size() != j.name.size()) {
        throw FormatError(path, 0,
                          MessageWhere(m) + ": needs positions of joints '" + opt.yaw_joint +
                              "' and '" + opt.pitch_joint +
                              "' (import.yaw_joint, "
                              "import.pitch_joint); it has" +
                              (names.empty() ? " none" : names) + " with " +
                              std::to_string(j.position.size()) + " positions");
      }
      joints.push_back({j.header.stamp.Seconds(), j.position[iy], j.position[ip]});
      joint_ns.push_back(j.header.stamp.Ns());
    } else if (*m.topic == opt.pose_topic) {
      pose = formats::DecodePoseStamped(m.data, m.size, m.wire);
      have_pose = true;
    } else {
      Img im;
      im.bytes = ImageBytes(*m.datatype, m.data, m.size, m.wire, &im.stamp_ns, &im.ext);
      walk.camera_order.Next(path, m, im.stamp_ns);
      im.where = MessageWhere(m);
      im.bag_ns = m.bag_time_ns;
      images.push_back(std::move(im));
    }
  });
  const double tol = opt.gimbal_tolerance_deg * M_PI / 180;
  const std::vector<GimbalState> states = SplitGimbalStates(joints, tol, opt.gimbal_min_state_s);
  if (states.empty()) {
    throw FormatError(path, 0,
                      "topic " + opt.joint_topic +
                          ": no stable gimbal state (yaw and pitch "
                          "within " +
                          formats::FormatDouble(opt.gimbal_tolerance_deg) + " deg for at least " +
                          formats::FormatDouble(opt.gimbal_min_state_s) + " s) in " +
                          std::to_string(joints.size()) + " samples");
  }
  const fs::path dir = root / "stations" / sid;
  fs::create_directories(dir / "scans");
  if (!opt.camera_topic.empty()) fs::create_directories(dir / "images");
  std::vector<formats::ScanRow> scans;
  std::vector<formats::StationImageRow> simages;
  for (size_t k = 0; k < states.size(); ++k) {
    const GimbalState& s = states[k];
    const int64_t t0 = joint_ns[s.first], t1 = joint_ns[s.first + s.samples - 1];
    bool with_time = true;
    for (const auto& f : frames) with_time = with_time && !f.t_ns.empty();
    formats::PointCloud c = EmptyCloud(with_time);
    for (const auto& f : frames) AppendPoints(f, t0, t0, t1, &c);
    if (c.size() == 0) {
      throw FormatError(path, 0,
                        "topic " + opt.lidar_topic + ": no points in gimbal state " +
                            std::to_string(k) + " (" + formats::FormatFixed(s.stamp_start, 3) +
                            " .. " + formats::FormatFixed(s.stamp_end, 3) + " s)");
    }
    const std::string file = Numbered("%03zu.pcd", k);
    WritePayload((dir / "scans" / file).string(), formats::EncodePcd(c, enc));
    scans.push_back({int(k), s.pitch_deg, s.yaw_deg, NsToSeconds(t0), NsToSeconds(t1), file, 0});
    res->points += c.size();
    size_t n = 0;
    for (const auto& im : images) {
      if (im.stamp_ns < t0 || im.stamp_ns > t1) continue;
      const std::string name = Numbered("%03zu_", k) + Numbered("%02zu.", n++) + im.ext;
      WritePayload((dir / "images" / name).string(), im.bytes);
      simages.push_back({int(k), name, walk.Exposure(im.bag_ns, im.where), 0});
    }
  }
  if (have_pose) {
    formats::Station st;
    st.id = sid;
    const double* q = pose.orientation;
    st.map_from_base.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().matrix();
    st.map_from_base.translation() = Eigen::Vector3d(pose.position);
    formats::WriteStationYaml((dir / "station.yaml").string(), st);
  }
  formats::WriteScansCsv((dir / "scans.csv").string(), scans);
  if (!opt.camera_topic.empty())
    formats::WriteStationImagesCsv((dir / "images.csv").string(), simages);
  log->info("station {}: {} gimbal states, {} images (of {}) from {}", sid, scans.size(),
            simages.size(), images.size(), path);
  ++res->stations;
  res->scans += scans.size();
  res->station_images += simages.size();
  res->bag_bytes += walk.bag().file_bytes();
}

}  // namespace

ImportResult ImportSession(const ImportRequest& req, const ImportOptions& opt,
                           spdlog::logger* log) {
  const fs::path dest = fs::absolute(req.out);
  std::error_code ec;
  if (fs::exists(dest, ec) && !(fs::is_directory(dest) && fs::is_empty(dest))) {
    throw DataError("import: --out " + req.out + " exists and is not an empty folder");
  }
  // The rig file is checked right after the run bag's index is read, before any message: a
  // missing key fails in a second.
  const double start = formats::OpenRosBag(req.run_bag)->start_time_s();
  formats::SessionMeta meta = ReadRig(req.rig_yaml, start);
  const fs::path tmp = dest.parent_path() /
                       ("." + dest.filename().string() + ".import-" + std::to_string(::getpid()));
  const auto enc = opt.pcd_encoding == "binary_compressed" ? formats::PcdEncoding::kBinaryCompressed
                                                           : formats::PcdEncoding::kBinary;
  ImportResult res;
  res.session_id = meta.session_id;
  try {
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    ImportRun(req.run_bag, tmp, opt, enc, log, &res);
    for (const auto& [sid, bag] : req.stations) ImportStation(sid, bag, tmp, opt, enc, log, &res);
    formats::WriteSessionYaml((tmp / "session.yaml").string(), meta);
    SyncFolder(tmp.string());
    if (fs::exists(dest)) fs::remove(dest);  // an empty folder
    fs::rename(tmp, dest);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return res;
}

}  // namespace hm::importer
