#include "formats/ros1_bag.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <filesystem>
#include <map>

#include "formats/error.h"
#include "formats/ros1_bag_check.h"

namespace hm::formats {

struct Ros1BagReader::Impl {
  rosbag::Bag bag;
};

namespace {

// The Stream concept rosbag's MessageInstance::write() fills: advance(n) hands out n bytes.
struct ByteSink {
  std::vector<uint8_t>* buf;
  uint8_t* advance(uint32_t n) {
    buf->resize(n);
    return buf->data();
  }
};

}  // namespace

Ros1BagReader::Ros1BagReader(const std::string& path) : path_(path), impl_(new Impl) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw FormatError(path, 0, "no such file");
  }
  file_bytes_ = std::filesystem::file_size(path, ec);
  CheckRos1BagRecords(path, file_bytes_);  // rosbag trusts every length it reads
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw FormatError(path, 0,
                      std::string("not a readable ROS 1 bag (format 2.0, indexed): ") + e.what());
  }
  try {
    rosbag::View all(impl_->bag);
    std::map<std::string, RosTopicInfo> by_topic;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      auto [it, fresh] =
          by_topic.emplace(c->topic, RosTopicInfo{c->topic, c->datatype, c->md5sum, 0});
      if (!fresh && (it->second.datatype != c->datatype || it->second.md5sum != c->md5sum)) {
        throw FormatError(path, 0,
                          "topic " + c->topic + ": connections disagree on the type (" +
                              it->second.datatype + " " + it->second.md5sum + " vs " + c->datatype +
                              " " + c->md5sum + ")");
      }
    }
    for (auto& [name, info] : by_topic) {
      rosbag::View v(impl_->bag, rosbag::TopicQuery(name));
      info.messages = v.size();
      topics_.push_back(info);
    }
    if (all.size() > 0) {
      start_s_ = all.getBeginTime().toSec();
      end_s_ = all.getEndTime().toSec();
    }
  } catch (const FormatError&) {
    throw;
  } catch (const std::exception& e) {
    throw FormatError(path, 0, std::string("corrupt bag index: ") + e.what());
  }
}

Ros1BagReader::~Ros1BagReader() = default;

void Ros1BagReader::ForEach(const std::vector<std::string>& topics,
                            const std::function<void(const RosBagMessage&)>& fn) const {
  std::map<std::string, size_t> counts;
  std::string last_topic;
  size_t last_index = 0;
  std::vector<uint8_t> buf;
  auto after = [&] {
    return last_topic.empty()
               ? std::string("at the first message")
               : "after topic " + last_topic + " message " + std::to_string(last_index);
  };
  rosbag::View view(impl_->bag, rosbag::TopicQuery(topics));
  rosbag::View::iterator it;
  try {
    it = view.begin();
  } catch (const std::exception& e) {
    throw FormatError(path_, 0,
                      "first message: corrupt or truncated chunk: " + std::string(e.what()));
  }
  while (true) {
    try {
      if (it == view.end()) break;
    } catch (const std::exception& e) {
      throw FormatError(path_, 0, after() + ": corrupt or truncated chunk: " + e.what());
    }
    const rosbag::MessageInstance* mp = nullptr;
    try {
      mp = &*it;
    } catch (const std::exception& e) {
      throw FormatError(path_, 0, after() + ": corrupt index entry: " + e.what());
    }
    const rosbag::MessageInstance& m = *mp;
    last_topic = m.getTopic();
    last_index = counts[last_topic];
    try {
      ByteSink sink{&buf};
      buf.clear();
      m.write(sink);
    } catch (const std::exception& e) {
      throw FormatError(path_, 0,
                        "topic " + last_topic + " message " + std::to_string(last_index) +
                            ": corrupt or truncated chunk: " + e.what());
    }
    RosBagMessage msg;
    msg.topic = &m.getTopic();
    msg.datatype = &m.getDataType();
    msg.index = last_index;
    msg.bag_time_s = m.getTime().toSec();
    msg.bag_time_ns = int64_t(m.getTime().toNSec());
    msg.data = buf.data();
    msg.size = buf.size();
    fn(msg);
    ++counts[last_topic];
    try {
      ++it;
    } catch (const std::exception& e) {
      throw FormatError(path_, 0, after() + ": corrupt or truncated chunk: " + e.what());
    }
  }
}

}  // namespace hm::formats
