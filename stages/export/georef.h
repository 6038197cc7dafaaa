// Georeferencing of map-frame points (FRAMES.md): map → ENU at the session's origin (rotation
// by the heading about z, origin at the map origin) → WGS84 geodetic (GeographicLib
// LocalCartesian) → UTM easting/northing (GeographicLib UTMUPS, the zone of the EPSG code),
// height = WGS84 ellipsoidal height. The CRS's WKT comes from PROJ's database. Without a
// georeference the output stays in the local map frame with no CRS.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "formats/session.h"

namespace hm::exporter {

// What the EPSG code of a session means to us.
struct UtmCrs {
  int epsg = 0;       // e.g. 32650
  int zone = 0;       // 1..60
  bool north = true;  // 326xx north, 327xx south
};

// Parses "EPSG:326zz" / "EPSG:327zz" (WGS 84 / UTM). Throws std::invalid_argument naming the
// code otherwise (other projected CRSs are not implemented, and say so).
UtmCrs ParseUtmEpsg(const std::string& crs);

// The OGC WKT of "EPSG:<code>" from PROJ. `wkt2` selects WKT2:2019, else WKT1 (GDAL dialect,
// what most LAS readers expect). Throws std::runtime_error when PROJ does not know the code.
std::string CrsWkt(const std::string& crs, bool wkt2);

class Georeferencer {
 public:
  // Throws std::invalid_argument for a present georeference with a bad origin or CRS.
  explicit Georeferencer(const formats::Georeference& g);
  ~Georeferencer();
  Georeferencer(const Georeferencer&) = delete;
  Georeferencer& operator=(const Georeferencer&) = delete;

  bool georeferenced() const { return present_; }
  const UtmCrs& crs() const { return crs_; }
  // enu_from_map: rotation about z taking the map x axis to azimuth heading_deg.
  const Eigen::Isometry3d& enu_from_map() const { return enu_from_map_; }
  // Map point → (easting, northing, ellipsoidal height) [m], or the map point itself in a
  // local frame. Thread-safe.
  Eigen::Vector3d Apply(const Eigen::Vector3d& p_map) const;
  // Map point → (latitude, longitude [deg], height [m]); requires georeferenced().
  Eigen::Vector3d Geodetic(const Eigen::Vector3d& p_map) const;
  // Applies to every point (OpenMP).
  std::vector<Eigen::Vector3d> ApplyAll(const std::vector<Eigen::Vector3d>& p_map) const;

 private:
  struct Impl;
  bool present_ = false;
  UtmCrs crs_;
  Eigen::Isometry3d enu_from_map_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<Impl> impl_;
};

}  // namespace hm::exporter
