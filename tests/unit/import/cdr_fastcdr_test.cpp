// Our CDR decoders (formats/ros1_msgs.h, RosWire::kCdr) on bodies serialized by eProsima Fast
// CDR (Debian's libfastcdr-dev), the serializer of ROS 2's default middleware: fields written
// in the order of the ROS 2 .msg definitions, the way rosidl's Fast CDR type support does
// (encapsulation, then `cdr << field` per field; strings and sequences by Fast CDR's own rules).
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/ros1_msgs.h"

namespace hm::formats {
namespace {

class Body {
 public:
  Body() : cdr_(buf_, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  eprosima::fastcdr::Cdr& cdr() { return cdr_; }
  void Header(int32_t sec, uint32_t nsec, const std::string& frame) {
    cdr_ << sec << nsec << frame;
  }
  std::vector<uint8_t> Bytes() {
    const auto* p = reinterpret_cast<const uint8_t*>(buf_.getBuffer());
    return std::vector<uint8_t>(p, p + cdr_.getSerializedDataLength());
  }

 private:
  eprosima::fastcdr::FastBuffer buf_;
  eprosima::fastcdr::Cdr cdr_;
};

TEST(CdrFastCdr, ImuDecodes) {
  Body b;
  b.Header(1797062400, 123456789, "livox_frame");
  const double zero9[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  b.cdr() << 0.1 << 0.2 << 0.3 << 0.9;  // orientation x y z w
  b.cdr().serializeArray(zero9, 9);
  b.cdr() << 1.5 << -2.5 << 3.25;  // angular_velocity
  b.cdr().serializeArray(zero9, 9);
  b.cdr() << 0.01 << 0.02 << 1.0;  // linear_acceleration
  b.cdr().serializeArray(zero9, 9);
  const auto bytes = b.Bytes();
  const ImuMsg m = DecodeImu(bytes.data(), bytes.size(), RosWire::kCdr);
  EXPECT_EQ(m.header.stamp.sec, 1797062400u);
  EXPECT_EQ(m.header.stamp.nsec, 123456789u);
  EXPECT_EQ(m.header.frame_id, "livox_frame");
  EXPECT_EQ(m.orientation[3], 0.9);
  EXPECT_EQ(m.angular_velocity[1], -2.5);
  EXPECT_EQ(m.linear_acceleration[2], 1.0);
  // Cut short, the body names the field where it ends.
  try {
    DecodeImu(bytes.data(), bytes.size() - 8, RosWire::kCdr);
    ADD_FAILURE() << "no error";
  } catch (const RosDecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("linear_acceleration_covariance"), std::string::npos)
        << e.what();
  }
}

TEST(CdrFastCdr, CustomMsgWithItsPaddedPointsDecodes) {
  Body b;
  b.Header(1797062400, 5, "livox");  // frame_id of 5 + NUL: timebase needs padding to 8
  const uint64_t timebase = 1797062400000000005ULL;
  b.cdr() << timebase << uint32_t(3) << uint8_t(7);
  const uint8_t rsvd[3] = {0, 0, 0};
  b.cdr().serializeArray(rsvd, 3);
  b.cdr() << uint32_t(3);  // points: a sequence of CustomPoint structs
  for (uint32_t i = 0; i < 3; ++i) {
    b.cdr() << uint32_t(1000 * i) << float(i) << float(-1.5f * i) << float(0.25f) << uint8_t(10 + i)
            << uint8_t(i) << uint8_t(3 - i);
  }
  const auto bytes = b.Bytes();
  const LivoxCustomMsg m = DecodeLivoxCustomMsg(bytes.data(), bytes.size(), RosWire::kCdr);
  EXPECT_EQ(m.timebase, timebase);
  EXPECT_EQ(m.lidar_id, 7);
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.points[2].offset_time, 2000u);
  EXPECT_EQ(m.points[2].y, -3.0f);
  EXPECT_EQ(m.points[2].reflectivity, 12);
  EXPECT_EQ(m.points[2].line, 1);
  EXPECT_EQ(m.points[1].tag, 1);
}

TEST(CdrFastCdr, JointStateAndPointCloud2Decode) {
  Body j;
  j.Header(10, 20, "gimbal");
  j.cdr() << std::vector<std::string>{"pitch", "yaw"} << std::vector<double>{0.5, -1.25}
          << std::vector<double>{} << std::vector<double>{};
  auto bytes = j.Bytes();
  const JointStateMsg js = DecodeJointState(bytes.data(), bytes.size(), RosWire::kCdr);
  EXPECT_EQ(js.name, (std::vector<std::string>{"pitch", "yaw"}));
  EXPECT_EQ(js.position, (std::vector<double>{0.5, -1.25}));

  Body p;
  p.Header(10, 20, "l");
  p.cdr() << uint32_t(1) << uint32_t(2) << uint32_t(2);  // height, width, fields
  p.cdr() << std::string("x") << uint32_t(0) << uint8_t(7) << uint32_t(1);
  p.cdr() << std::string("intensity") << uint32_t(4) << uint8_t(7) << uint32_t(1);
  const float pts[4] = {1.5f, 20.0f, -2.0f, 30.0f};
  const std::vector<uint8_t> data(reinterpret_cast<const uint8_t*>(pts),
                                  reinterpret_cast<const uint8_t*>(pts) + sizeof(pts));
  p.cdr() << false << uint32_t(8) << uint32_t(16) << data << true;  // ... data, is_dense
  bytes = p.Bytes();
  const PointCloud2Msg pc = DecodePointCloud2(bytes.data(), bytes.size(), RosWire::kCdr);
  ASSERT_EQ(pc.fields.size(), 2u);
  EXPECT_EQ(pc.fields[1].name, "intensity");
  EXPECT_TRUE(pc.is_dense);
  EXPECT_EQ(PointCloud2Value(pc, pc.fields[0], 1), -2.0);
  EXPECT_EQ(PointCloud2Value(pc, pc.fields[1], 1), 30.0);
}

}  // namespace
}  // namespace hm::formats
