// A recording of ROS messages, whichever container holds it: a ROS 1 bag (formats/ros1_bag.h)
// or a ROS 2 bag directory / .db3 file (formats/ros2_bag.h). import reads both through this.
// Message bodies are handed over as bytes with their wire format (formats/ros1_msgs.h decodes
// both).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "formats/ros1_msgs.h"

namespace hm::formats {

// One topic of the bag (all its connections must agree on type and md5).
struct RosTopicInfo {
  std::string topic;
  std::string datatype;  // ROS 1 spelling, e.g. "sensor_msgs/Imu" (ROS 2's ".../msg/..." too)
  std::string md5sum;    // "" in a ROS 2 bag (it records no md5)
  size_t messages = 0;
};

struct RosBagMessage {
  const std::string* topic = nullptr;
  const std::string* datatype = nullptr;
  size_t index = 0;         // 0-based count of this message within its topic
  double bag_time_s = 0;    // receive time recorded by the bag [s]
  int64_t bag_time_ns = 0;  // the same, exact [ns since the epoch]
  RosWire wire = RosWire::kRos1;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

class RosBag {
 public:
  virtual ~RosBag() = default;
  virtual const std::string& path() const = 0;
  // Every topic, sorted by name.
  virtual const std::vector<RosTopicInfo>& topics() const = 0;
  virtual double start_time_s() const = 0;
  virtual uint64_t file_bytes() const = 0;
  // ROS 1 bags carry each type's md5; ROS 2 bags only its name.
  virtual bool has_md5() const = 0;
  // Calls fn for every message of `topics`, in bag time order. A container problem throws
  // FormatError naming the bag, the topic and the message index; exceptions thrown by fn pass
  // through unchanged.
  virtual void ForEach(const std::vector<std::string>& topics,
                       const std::function<void(const RosBagMessage&)>& fn) const = 0;
  // nullptr when the bag has no such topic.
  const RosTopicInfo* Find(const std::string& topic) const {
    for (const auto& t : topics()) {
      if (t.topic == topic) return &t;
    }
    return nullptr;
  }
};

// A directory (ROS 2: metadata.yaml + .db3) or a .db3 file → ROS 2 reader; anything else →
// ROS 1. Throws FormatError naming the path.
std::unique_ptr<RosBag> OpenRosBag(const std::string& path);

}  // namespace hm::formats
