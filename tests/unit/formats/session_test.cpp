#include "formats/session.h"

#include <gtest/gtest.h>

#include "formats/yaml_util.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

TEST(SessionYaml, FixtureParsesCleanly) {
  test::TempDir d("sess");
  test::WriteValidSession(d.path());
  Diagnostics diag;
  SessionMeta m = SessionMetaFromYaml(LoadYamlFile(d / "session.yaml"), "session.yaml", &diag);
  for (const auto& p : diag.problems()) ADD_FAILURE() << p.ToString();
  EXPECT_EQ(m.session_id, "fixture-1");
  EXPECT_EQ(m.camera.image.rows, 48);
  EXPECT_TRUE(m.calibration.present);
  EXPECT_TRUE(m.roi.present);
  // Canonical form round trips.
  Diagnostics d2;
  SessionMeta m2 = SessionMetaFromYaml(SessionMetaToYaml(m), "x", &d2);
  EXPECT_TRUE(d2.ok());
  EXPECT_EQ(YamlToString(SessionMetaToYaml(m2)), YamlToString(SessionMetaToYaml(m)));
}

TEST(SessionYaml, CollectsSeveralProblemsWithKeys) {
  YAML::Node n = YAML::Load(
      "format_version: 1\nsession_id: 'a b'\nsite: s\nrecorded_at: yesterday\nbogus: 1\n"
      "rig: {imu: {acc_unit: furlong}}\n");
  Diagnostics diag;
  SessionMetaFromYaml(n, "session.yaml", &diag);
  std::string all;
  for (const auto& p : diag.problems()) all += p.ToString() + "\n";
  EXPECT_NE(all.find("session_id"), std::string::npos) << all;
  EXPECT_NE(all.find("recorded_at"), std::string::npos) << all;
  EXPECT_NE(all.find("unknown key 'bogus'"), std::string::npos) << all;
  EXPECT_NE(all.find("rig.imu.acc_unit"), std::string::npos) << all;
  EXPECT_NE(all.find("rig.lidar.model: missing"), std::string::npos) << all;
  EXPECT_GE(diag.size(), 5u);
}

TEST(SessionYaml, UnknownVersionStopsEarly) {
  Diagnostics diag;
  SessionMetaFromYaml(YAML::Load("format_version: 2\n"), "session.yaml", &diag);
  ASSERT_EQ(diag.size(), 1u);
  EXPECT_NE(diag.problems()[0].message.find("unknown version 2"), std::string::npos);
}

}  // namespace
}  // namespace hm::formats
