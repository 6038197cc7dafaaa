// The simulator's defaults live in configs/simulate.yaml only: DefaultSimOptions binds that file
// (every key, no preset), --set style overrides apply, unknown keys are errors.
#include "sim/config.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stages/common/options.h"

namespace hm::sim {
namespace {

TEST(SimConfig, DefaultsAreSimulateYamlKeyForKey) {
  const YAML::Node yaml = YAML::Load(EmbeddedConfigs().at("simulate.yaml"))["simulate"];
  YAML::Node resolved;
  BindSimOptions(YAML::Clone(yaml), &resolved);
  int scalars = 0;
  for (auto sub = yaml.begin(); sub != yaml.end(); ++sub) {
    const std::string name = sub->first.Scalar();
    for (auto kv = sub->second.begin(); kv != sub->second.end(); ++kv) {
      const std::string key = kv->first.Scalar();
      ASSERT_TRUE(resolved[name][key].IsDefined()) << name << "." << key << " is not bound";
      if (!kv->second.IsScalar()) continue;
      ++scalars;
      double want = 0, got = 0;
      if (YAML::convert<double>::decode(kv->second, want) &&
          YAML::convert<double>::decode(resolved[name][key], got)) {
        EXPECT_EQ(got, want) << name << "." << key;
      } else {
        EXPECT_EQ(resolved[name][key].as<std::string>(), kv->second.as<std::string>())
            << name << "." << key;
      }
    }
  }
  EXPECT_GT(scalars, 80);
  const SimOptions o = DefaultSimOptions();
  EXPECT_EQ(o.lidar.points_per_s, yaml["lidar"]["points_per_s"].as<double>());
  EXPECT_EQ(o.camera.a_px, yaml["camera"]["a_px"].as<std::vector<double>>());
  EXPECT_EQ(o.station.pitch_deg, yaml["station"]["pitch_deg"].as<std::vector<double>>());
  EXPECT_EQ(o.tls.format, yaml["tls"]["format"].as<std::string>());
  EXPECT_EQ(o.recorded_at, yaml["session"]["recorded_at"].as<std::string>());
}

TEST(SimConfig, SetsOverrideAndUnknownKeysFail) {
  EXPECT_EQ(DefaultSimOptions({"lidar.channels=6"}).lidar.channels, 6);
  EXPECT_EQ(DefaultSimOptions({"simulate.scene.posters=1"}).scene.posters, 1);
  EXPECT_THROW(DefaultSimOptions({"lidar.no_such_key=1"}), ConfigError);
  EXPECT_THROW(DefaultSimOptions({"lidar.channels=0"}), ConfigError);  // range [1, 64]
}

TEST(SimConfig, PresetsOverrideTheDefaults) {
  // tiny shrinks the camera; the defaults are the full-size ring camera of simulate.yaml.
  EXPECT_NE(PresetOptions("tiny", 1).camera.rows, DefaultSimOptions().camera.rows);
}

}  // namespace
}  // namespace hm::sim
