// ROS 2 bags in rosbag2's sqlite3 storage: a directory with metadata.yaml and its .db3 files
// (or one .db3 file alone), read through Debian's libsqlite3 (opened immutable: the recording
// is never written). Tables topics(id, name, type, serialization_format, ...) and
// messages(id, topic_id, timestamp [ns], data); bodies are CDR (formats/ros1_msgs.h decodes
// them). Not read: MCAP storage and compressed bags (both refused by name).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "formats/ros_bag.h"

namespace hm::formats {

class Ros2BagReader : public RosBag {
 public:
  // Throws FormatError naming metadata.yaml (and its line) or the .db3 file.
  explicit Ros2BagReader(const std::string& path);
  ~Ros2BagReader() override;
  Ros2BagReader(const Ros2BagReader&) = delete;
  Ros2BagReader& operator=(const Ros2BagReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<RosTopicInfo>& topics() const override { return topics_; }
  double start_time_s() const override { return double(start_ns_) * 1e-9; }
  uint64_t file_bytes() const override { return file_bytes_; }
  bool has_md5() const override { return false; }
  void ForEach(const std::vector<std::string>& topics,
               const std::function<void(const RosBagMessage&)>& fn) const override;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  std::vector<RosTopicInfo> topics_;
  int64_t start_ns_ = 0;
  uint64_t file_bytes_ = 0;
};

}  // namespace hm::formats
