// The simulator's georeference section: on in the demo preset (a real origin in its UTM zone),
// off elsewhere, and a CRS that is not the origin's UTM zone is a config error naming both.
#include <gtest/gtest.h>

#include "sim/config.h"
#include "stages/common/options.h"

namespace hm::sim {
namespace {

TEST(SimGeoreference, OnInTheDemoPresetOffInTiny) {
  const SimOptions demo = PresetOptions("demo", 1);
  EXPECT_TRUE(demo.georeference.enabled);
  EXPECT_EQ(demo.georeference.crs, "EPSG:32650");
  EXPECT_NEAR(demo.georeference.lat_deg, 22.3364, 1e-9);
  EXPECT_NEAR(demo.georeference.lon_deg, 114.2635, 1e-9);
  EXPECT_FALSE(PresetOptions("tiny", 1).georeference.enabled);
  EXPECT_TRUE(PresetOptions("tiny", 1, {"georeference.enabled=true"}).georeference.enabled);
}

TEST(SimGeoreference, ACrsOutsideTheOriginsZoneIsAConfigError) {
  try {
    PresetOptions("tiny", 1, {"georeference.enabled=true", "georeference.crs=EPSG:32633"});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("georeference.crs EPSG:32633"), std::string::npos) << what;
    EXPECT_NE(what.find("(EPSG:32650)"), std::string::npos) << what;
  }
  // Southern hemisphere, zone 1: EPSG:32701.
  EXPECT_NO_THROW(PresetOptions("tiny", 1,
                                {"georeference.enabled=true", "georeference.lat_deg=-33.9",
                                 "georeference.lon_deg=-178.5", "georeference.crs=EPSG:32701"}));
}

}  // namespace
}  // namespace hm::sim
