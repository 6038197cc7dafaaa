// Georeferencing: the EPSG parser, PROJ's WKT, and our map → UTM chain checked against PROJ's
// own transformation (an independent implementation) and against geodesic distances.
#include "stages/export/georef.h"

#include <gtest/gtest.h>
#include <proj.h>

#include <GeographicLib/Geodesic.hpp>

#include "stages/common/geometry.h"

namespace hm::exporter {
namespace {

formats::Georeference Shanghai(double heading_deg) {
  formats::Georeference g;
  g.present = true;
  g.lat_deg = 31.2304;
  g.lon_deg = 121.4737;
  g.h_m = 12.0;
  g.heading_deg = heading_deg;
  g.crs = "EPSG:32651";
  return g;
}

// lat/lon [deg] → UTM through PROJ (EPSG:4326 axis order is lat, lon).
Eigen::Vector2d ProjUtm(double lat, double lon, const std::string& crs) {
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* t = proj_create_crs_to_crs(ctx, "EPSG:4326", crs.c_str(), nullptr);
  EXPECT_NE(t, nullptr);
  PJ_COORD c = proj_coord(lat, lon, 0, 0);
  PJ_COORD out = proj_trans(t, PJ_FWD, c);
  proj_destroy(t);
  proj_context_destroy(ctx);
  return {out.xy.x, out.xy.y};
}

TEST(Georef, ParsesUtmCodesAndRejectsOthers) {
  EXPECT_EQ(ParseUtmEpsg("EPSG:32650").zone, 50);
  EXPECT_TRUE(ParseUtmEpsg("EPSG:32650").north);
  EXPECT_FALSE(ParseUtmEpsg("EPSG:32733").north);
  for (const char* bad : {"EPSG:4326", "EPSG:32661", "EPSG:32600", "32650", "EPSG:", "EPSG:3x"}) {
    EXPECT_THROW(ParseUtmEpsg(bad), std::invalid_argument) << bad;
  }
}

TEST(Georef, WktComesFromProj) {
  const std::string w1 = CrsWkt("EPSG:32651", false);
  EXPECT_EQ(w1.rfind("PROJCS[\"WGS 84 / UTM zone 51N\"", 0), 0u) << w1;
  EXPECT_NE(w1.find("AUTHORITY[\"EPSG\",\"32651\"]"), std::string::npos);
  const std::string w2 = CrsWkt("EPSG:32651", true);
  EXPECT_NE(w2.find("ID[\"EPSG\",32651]"), std::string::npos) << w2;
  EXPECT_THROW(CrsWkt("EPSG:999999", false), std::runtime_error);
}

TEST(Georef, MapToUtmAgreesWithProjAndGeodesics) {
  const GeographicLib::Geodesic& wgs = GeographicLib::Geodesic::WGS84();
  for (double heading : {0.0, 37.5, 90.0, 200.0}) {
    Georeferencer g(Shanghai(heading));
    ASSERT_TRUE(g.georeferenced());
    const Eigen::Vector3d o = g.Geodetic(Eigen::Vector3d::Zero());
    EXPECT_NEAR(o.x(), 31.2304, 1e-12);
    EXPECT_NEAR(o.z(), 12.0, 1e-9);
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(100, 0, 0), Eigen::Vector3d(-30, 250, 4), Eigen::Vector3d(0, 0, 0)}) {
      const Eigen::Vector3d geo = g.Geodetic(p);
      const Eigen::Vector3d utm = g.Apply(p);
      const Eigen::Vector2d ref = ProjUtm(geo.x(), geo.y(), "EPSG:32651");
      EXPECT_NEAR(utm.x(), ref.x(), 1e-3);
      EXPECT_NEAR(utm.y(), ref.y(), 1e-3);
      if (p.head<2>().norm() == 0) continue;
      // The map x axis points at azimuth `heading`: distance and azimuth from the origin.
      double s12 = 0, azi1 = 0, azi2 = 0;
      wgs.Inverse(o.x(), o.y(), geo.x(), geo.y(), s12, azi1, azi2);
      EXPECT_NEAR(s12, p.head<2>().norm(), 0.01);
      const double expect_az = heading - std::atan2(p.y(), p.x()) / kDeg;
      EXPECT_NEAR(std::remainder(azi1 - expect_az, 360.0), 0.0, 1e-3) << heading;
    }
  }
}

TEST(Georef, LocalFrameIsIdentityAndBadOriginsFail) {
  Georeferencer local(formats::Georeference{});
  EXPECT_FALSE(local.georeferenced());
  EXPECT_EQ(local.Apply(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 2, 3));
  formats::Georeference polar = Shanghai(0);
  polar.lat_deg = 88;
  EXPECT_THROW(Georeferencer{polar}, std::invalid_argument);
  formats::Georeference other = Shanghai(0);
  other.crs = "EPSG:3857";
  EXPECT_THROW(Georeferencer{other}, std::invalid_argument);
}

}  // namespace
}  // namespace hm::exporter
