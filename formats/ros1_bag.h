// ROS 1 bag files (format 2.0: chunks, uncompressed / bz2 / lz4) read through Debian's
// librosbag_storage, the reference implementation of the container. This file only walks the
// container; message bodies are handed over as bytes (formats/ros1_msgs.h decodes them). The
// ROS headers stay inside ros1_bag.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "formats/ros_bag.h"

namespace hm::formats {

class Ros1BagReader : public RosBag {
 public:
  // Opens and indexes the bag. Throws FormatError(path, 0, ...) for a file that is not a ROS 1
  // bag (or an unindexed / truncated one).
  explicit Ros1BagReader(const std::string& path);
  ~Ros1BagReader() override;
  Ros1BagReader(const Ros1BagReader&) = delete;
  Ros1BagReader& operator=(const Ros1BagReader&) = delete;

  const std::string& path() const override { return path_; }
  // Every topic, sorted by name. Throws FormatError when connections of one topic disagree.
  const std::vector<RosTopicInfo>& topics() const override { return topics_; }
  double start_time_s() const override { return start_s_; }
  double end_time_s() const { return end_s_; }
  uint64_t file_bytes() const override { return file_bytes_; }
  bool has_md5() const override { return true; }

  // Calls fn for every message of `topics`, in bag time order. A container problem met on
  // the way (a corrupt or truncated chunk) throws FormatError naming the bag, the topic and
  // the message index; exceptions thrown by fn pass through unchanged.
  void ForEach(const std::vector<std::string>& topics,
               const std::function<void(const RosBagMessage&)>& fn) const override;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  std::vector<RosTopicInfo> topics_;
  double start_s_ = 0, end_s_ = 0;
  uint64_t file_bytes_ = 0;
};

}  // namespace hm::formats
