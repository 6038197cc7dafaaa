// The ROS 1 decoders (formats/ros1_msgs.h) on bytes laid out by hand from the serialization
// rules, and import's pure parts: gimbal states, the Livox tag filter, PointCloud2 time fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "formats/ros1_msgs.h"
#include "stages/import/gimbal_states.h"
#include "stages/import/lidar_points.h"

namespace hm {
namespace {

class Bytes {
 public:
  template <typename T>
  Bytes& Put(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
    return *this;
  }
  Bytes& Str(const std::string& s) {
    Put<uint32_t>(uint32_t(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Bytes& Header(uint32_t sec, uint32_t nsec) {
    return Put<uint32_t>(7).Put(sec).Put(nsec).Str("f");
  }
  std::vector<uint8_t> b;
};

TEST(Ros1Msgs, CustomMsgLayout) {
  Bytes m;
  m.Header(100, 500).Put<uint64_t>(100000000600ULL).Put<uint32_t>(2).Put<uint8_t>(3);
  m.Put<uint8_t>(0).Put<uint8_t>(0).Put<uint8_t>(0).Put<uint32_t>(2);
  for (int i = 0; i < 2; ++i) {
    m.Put<uint32_t>(1000 * i).Put<float>(1.5f * i).Put<float>(2.f).Put<float>(-3.f);
    m.Put<uint8_t>(uint8_t(10 + i)).Put<uint8_t>(0x11).Put<uint8_t>(uint8_t(i));
  }
  auto c = formats::DecodeLivoxCustomMsg(m.b.data(), m.b.size());
  EXPECT_EQ(c.header.stamp.Ns(), 100000000500LL);
  EXPECT_EQ(c.timebase, 100000000600ULL);
  EXPECT_EQ(c.lidar_id, 3);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[1].offset_time, 1000u);
  EXPECT_FLOAT_EQ(c.points[1].x, 1.5f);
  EXPECT_EQ(c.points[1].reflectivity, 11);
  EXPECT_EQ(c.points[1].tag, 0x11);
  auto f = importer::FrameFromCustomMsg(c);
  EXPECT_EQ(f.t_ns[0], 100);  // timebase - header stamp
  EXPECT_EQ(f.t_ns[1], 1100);
  // Truncated, and trailing bytes: both are errors naming what went wrong.
  EXPECT_THROW(formats::DecodeLivoxCustomMsg(m.b.data(), m.b.size() - 1), formats::RosDecodeError);
  m.Put<uint8_t>(0);
  try {
    formats::DecodeLivoxCustomMsg(m.b.data(), m.b.size());
    FAIL();
  } catch (const formats::RosDecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("1 bytes left"), std::string::npos) << e.what();
  }
}

TEST(Ros1Msgs, ImuAndJointState) {
  Bytes m;
  m.Header(5, 0);
  for (double v : {0., 0., 0., 1.}) m.Put(v);
  for (int i = 0; i < 9; ++i) m.Put(0.0);
  for (double v : {0.1, 0.2, 0.3}) m.Put(v);
  for (int i = 0; i < 9; ++i) m.Put(0.0);
  for (double v : {0.0, 0.0, 1.0}) m.Put(v);
  for (int i = 0; i < 9; ++i) m.Put(0.0);
  auto u = formats::DecodeImu(m.b.data(), m.b.size());
  EXPECT_DOUBLE_EQ(u.angular_velocity[1], 0.2);
  EXPECT_DOUBLE_EQ(u.linear_acceleration[2], 1.0);
  Bytes j;
  j.Header(6, 0).Put<uint32_t>(2).Str("yaw").Str("pitch");
  j.Put<uint32_t>(2).Put(0.5).Put(-0.25).Put<uint32_t>(0).Put<uint32_t>(0);
  auto js = formats::DecodeJointState(j.b.data(), j.b.size());
  ASSERT_EQ(js.name.size(), 2u);
  EXPECT_EQ(js.name[1], "pitch");
  EXPECT_DOUBLE_EQ(js.position[1], -0.25);
  // An array count that runs past the end is refused before allocating.
  Bytes bad;
  bad.Header(6, 0).Put<uint32_t>(0x7fffffff);
  EXPECT_THROW(formats::DecodeJointState(bad.b.data(), bad.b.size()), formats::RosDecodeError);
}

formats::PointCloud2Msg Cloud(const std::vector<formats::RosPointField>& fields, uint32_t step,
                              const std::vector<uint8_t>& data, uint32_t n) {
  formats::PointCloud2Msg m;
  m.header.stamp = {10, 0};
  m.height = 1;
  m.width = n;
  m.fields = fields;
  m.point_step = step;
  m.row_step = step * n;
  m.data = data.data();
  m.data_size = data.size();
  return m;
}

TEST(ImportLidar, PointCloud2TimeFieldsByTheDocumentedRule) {
  // FAST-LIO layout: x y z intensity curvature (ms since stamp); NaN points are skipped.
  Bytes d;
  for (float v : {1.f, 2.f, 3.f, 7.f, 12.5f}) d.Put(v);
  for (float v : {NAN, 0.f, 0.f, 7.f, 1.f}) d.Put(v);
  auto m = Cloud({{"x", 0, 7, 1},
                  {"y", 4, 7, 1},
                  {"z", 8, 7, 1},
                  {"intensity", 12, 7, 1},
                  {"curvature", 16, 7, 1}},
                 20, d.b, 2);
  std::string rule;
  auto f = importer::FrameFromPointCloud2(m, &rule);
  EXPECT_EQ(rule, "curvature [ms since stamp, FAST-LIO]");
  ASSERT_EQ(f.xyz.size(), 1u);
  EXPECT_EQ(f.t_ns[0], 12500000);
  // reflectivity stands for intensity; offset_time wins over curvature.
  Bytes e;
  e.Put(1.f).Put(2.f).Put(3.f).Put<uint8_t>(9).Put<uint32_t>(777).Put(5.f);
  m = Cloud({{"x", 0, 7, 1},
             {"y", 4, 7, 1},
             {"z", 8, 7, 1},
             {"reflectivity", 12, 2, 1},
             {"offset_time", 13, 6, 1},
             {"curvature", 17, 7, 1}},
            21, e.b, 1);
  f = importer::FrameFromPointCloud2(m, &rule);
  EXPECT_EQ(rule, "offset_time [ns since stamp]");
  EXPECT_EQ(f.t_ns[0], 777);
  EXPECT_EQ(f.intensity[0], 9);
  // No intensity at all is an error, not a silent zero.
  m = Cloud({{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}}, 21, e.b, 1);
  EXPECT_THROW(importer::FrameFromPointCloud2(m, &rule), formats::RosDecodeError);
}

TEST(ImportLidar, LivoxTagNoiseLevels) {
  using importer::IsLivoxNoise;
  EXPECT_FALSE(IsLivoxNoise(0x11, 0));  // none keeps everything
  EXPECT_TRUE(IsLivoxNoise(0x01, 1));   // position: high-confidence noise
  EXPECT_FALSE(IsLivoxNoise(0x02, 1));  // moderate needs level 2
  EXPECT_TRUE(IsLivoxNoise(0x02, 2));
  EXPECT_TRUE(IsLivoxNoise(0x03, 3));
  EXPECT_TRUE(IsLivoxNoise(0x04, 1));   // intensity: high-confidence noise
  EXPECT_FALSE(IsLivoxNoise(0x0C, 3));  // intensity 11 is reserved
  EXPECT_FALSE(IsLivoxNoise(0x30, 3));  // return number bits are not noise
}

TEST(ImportGimbal, StatesAreStableRunsOfMinimumLength) {
  std::vector<importer::JointSample> s;
  auto deg = [](double d) { return d * M_PI / 180; };
  for (int i = 0; i <= 100; ++i) s.push_back({0.02 * i, deg(179.99), deg(0.001 * (i % 3))});
  for (int i = 1; i < 25; ++i) s.push_back({2 + 0.02 * i, deg(179.99 + 2 * i), deg(i)});
  for (int i = 0; i <= 30; ++i) s.push_back({2.5 + 0.02 * i, deg(-130), deg(25)});  // 0.6 s
  for (int i = 0; i <= 60; ++i) s.push_back({3.2 + 0.02 * i, deg(-130), deg(45)});
  auto st = importer::SplitGimbalStates(s, deg(0.05), 1.0);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_NEAR(st[0].stamp_start, 0, 1e-12);
  EXPECT_NEAR(st[0].stamp_end, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(st[0].yaw_deg), 179.99, 1e-9);  // no wrap-around average to 0
  EXPECT_NEAR(st[0].pitch_deg, 0.001, 1e-4);
  EXPECT_NEAR(st[1].yaw_deg, -130, 1e-9);
  EXPECT_NEAR(st[1].pitch_deg, 45, 1e-9);
  EXPECT_TRUE(importer::SplitGimbalStates(s, deg(0.05), 3.0).empty());
}

}  // namespace
}  // namespace hm
