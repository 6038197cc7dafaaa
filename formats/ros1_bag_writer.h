// ROS 1 bag files (format 2.0) written through Debian's librosbag_storage, the reference
// implementation of the container (the same library Ros1BagReader reads with). Bodies come
// serialized (formats/ros1_msgs_write.h); each topic's connection carries the type, md5sum and
// message definition, so python3-rosbag and `rosbag info` read the bag without .msg files.
// The ROS headers stay inside ros1_bag_writer.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "formats/ros1_msgs_write.h"

namespace hm::formats {

class Ros1BagWriter {
 public:
  // Opens "<path>.tmp-<pid>" for writing; Close() renames it onto path. compression: none | lz4
  // | bz2 (per chunk). Throws FormatError naming the file.
  Ros1BagWriter(const std::string& path, const std::string& compression);
  ~Ros1BagWriter();  // without Close(): the temporary file is removed
  Ros1BagWriter(const Ros1BagWriter&) = delete;
  Ros1BagWriter& operator=(const Ros1BagWriter&) = delete;

  // One message on topic (one connection per topic; its type must not change), received at
  // time_ns [ns since the Unix epoch, > 0]. Messages may come in any time order (the index
  // sorts them).
  void Write(const std::string& topic, const RosMessageType& type, int64_t time_ns,
             const std::vector<uint8_t>& body);
  // Writes the index, closes and renames onto the final path.
  void Close();

 private:
  struct Impl;
  std::string path_, temp_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hm::formats
