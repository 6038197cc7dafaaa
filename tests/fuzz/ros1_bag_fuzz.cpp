// ROS 1 bags as `hybridmap import` reads them: the container through librosbag_storage
// (formats/ros1_bag.cpp: open, index, every message of every topic) and each message body
// through the decoder of its type (formats/ros1_msgs.cpp). The seeds (make_bag_seeds.py) have
// uncompressed chunks, so mutated bytes reach the decoders. RosDecodeError is the decoders'
// documented refusal (import turns it into a FormatError naming the bag, topic and message).
#include <string>

#include "formats/ros1_bag.h"
#include "formats/ros1_msgs.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

void Decode(const hm::formats::RosBagMessage& m) {
  namespace f = hm::formats;
  const std::string& type = *m.datatype;
  try {
    if (type == "livox_ros_driver2/CustomMsg" || type == "livox_ros_driver/CustomMsg") {
      f::DecodeLivoxCustomMsg(m.data, m.size);
    } else if (type == "sensor_msgs/PointCloud2") {
      f::DecodePointCloud2(m.data, m.size);
    } else if (type == "sensor_msgs/Imu") {
      f::DecodeImu(m.data, m.size);
    } else if (type == "sensor_msgs/CompressedImage") {
      f::DecodeCompressedImage(m.data, m.size);
    } else if (type == "sensor_msgs/Image") {
      f::DecodeImage(m.data, m.size);
    } else if (type == "sensor_msgs/JointState") {
      f::DecodeJointState(m.data, m.size);
    } else if (type == "std_msgs/Float64" || type == "std_msgs/Float32") {
      f::DecodeStdFloat(type, m.data, m.size);
    }
  } catch (const f::RosDecodeError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("in.bag", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::Ros1BagReader bag(path);
    std::vector<std::string> topics;
    for (const auto& t : bag.topics()) topics.push_back(t.topic);
    bag.ForEach(topics, Decode);
  });
  return 0;
}
