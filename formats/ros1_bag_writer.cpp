#include "formats/ros1_bag_writer.h"

#include <rosbag/bag.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include "formats/error.h"

namespace hm::formats {
namespace {

// A message already serialized: rosbag's writer asks the ROS message traits for the type,
// md5sum and definition, and the Serializer for the bytes.
struct RawBody {
  const RosMessageType* type;
  const std::vector<uint8_t>* body;
};

}  // namespace
}  // namespace hm::formats

namespace ros::message_traits {
template <>
struct MD5Sum<hm::formats::RawBody> {
  static const char* value(const hm::formats::RawBody& m) { return m.type->md5sum.c_str(); }
};
template <>
struct DataType<hm::formats::RawBody> {
  static const char* value(const hm::formats::RawBody& m) { return m.type->datatype.c_str(); }
};
template <>
struct Definition<hm::formats::RawBody> {
  static const char* value(const hm::formats::RawBody& m) { return m.type->definition.c_str(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<hm::formats::RawBody> {
  template <typename Stream>
  static void write(Stream& stream, const hm::formats::RawBody& m) {
    if (!m.body->empty()) {
      std::memcpy(stream.advance(uint32_t(m.body->size())), m.body->data(), m.body->size());
    }
  }
  static uint32_t serializedLength(const hm::formats::RawBody& m) {
    return uint32_t(m.body->size());
  }
};
}  // namespace ros::serialization

namespace hm::formats {

struct Ros1BagWriter::Impl {
  rosbag::Bag bag;
  std::map<std::string, const RosMessageType*> topic_type;
  bool open = false;
};

Ros1BagWriter::Ros1BagWriter(const std::string& path, const std::string& compression)
    : path_(path), temp_(path + ".tmp-" + std::to_string(::getpid())), impl_(new Impl) {
  try {
    impl_->bag.open(temp_, rosbag::bagmode::Write);
    impl_->open = true;
  } catch (const std::exception& e) {
    throw FormatError(path, 0, std::string("cannot create the bag: ") + e.what());
  }
  if (compression == "lz4") {
    impl_->bag.setCompression(rosbag::compression::LZ4);
  } else if (compression == "bz2") {
    impl_->bag.setCompression(rosbag::compression::BZ2);
  } else if (compression != "none") {
    throw FormatError(path, 0, "compression '" + compression + "' is not none, lz4 or bz2");
  }
}

Ros1BagWriter::~Ros1BagWriter() {
  if (impl_->open) {
    try {
      impl_->bag.close();
    } catch (...) {
    }
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void Ros1BagWriter::Write(const std::string& topic, const RosMessageType& type, int64_t time_ns,
                          const std::vector<uint8_t>& body) {
  auto [it, fresh] = impl_->topic_type.emplace(topic, &type);
  if (!fresh && it->second->datatype != type.datatype) {
    throw FormatError(
        path_, 0, "topic " + topic + ": type " + type.datatype + " after " + it->second->datatype);
  }
  if (time_ns <= 0) {
    throw FormatError(path_, 0,
                      "topic " + topic + ": receive time " + std::to_string(time_ns) +
                          " ns is not after the epoch");
  }
  ros::Time t;
  t.fromNSec(uint64_t(time_ns));
  try {
    impl_->bag.write(topic, t, RawBody{&type, &body});
  } catch (const std::exception& e) {
    throw FormatError(path_, 0, "topic " + topic + ": cannot write: " + e.what());
  }
}

void Ros1BagWriter::Close() {
  try {
    impl_->bag.close();
    impl_->open = false;
  } catch (const std::exception& e) {
    throw FormatError(path_, 0, std::string("cannot close the bag: ") + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw FormatError(path_, 0, "cannot rename the bag into place: " + ec.message());
}

}  // namespace hm::formats
