#include "stages/export/georef.h"

#include <proj.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <stdexcept>

#include "stages/common/geometry.h"

namespace hm::exporter {

struct Georeferencer::Impl {
  GeographicLib::LocalCartesian local;
};

UtmCrs ParseUtmEpsg(const std::string& crs) {
  const std::string prefix = "EPSG:";
  const std::string digits = crs.size() > prefix.size() ? crs.substr(prefix.size()) : "";
  bool numeric = !digits.empty();
  for (char ch : digits) numeric = numeric && ch >= '0' && ch <= '9';
  if (crs.compare(0, prefix.size(), prefix) != 0 || !numeric || digits.size() > 6) {
    throw std::invalid_argument("georeference.crs '" + crs + "': expected EPSG:<code>");
  }
  UtmCrs out;
  out.epsg = std::stoi(digits);
  const int base = out.epsg / 100 * 100;
  out.zone = out.epsg % 100;
  if ((base != 32600 && base != 32700) || out.zone < 1 || out.zone > 60) {
    throw std::invalid_argument("georeference.crs '" + crs +
                                "': only WGS 84 / UTM (EPSG:32601-32660, 32701-32760) is "
                                "implemented");
  }
  out.north = base == 32600;
  return out;
}

std::string CrsWkt(const std::string& crs, bool wkt2) {
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* pj = proj_create(ctx, crs.c_str());
  if (!pj) {
    const std::string err = proj_context_errno_string(ctx, proj_context_errno(ctx));
    proj_context_destroy(ctx);
    throw std::runtime_error("PROJ does not know '" + crs + "': " + err);
  }
  const char* options[] = {"MULTILINE=NO", nullptr};
  const char* text = proj_as_wkt(ctx, pj, wkt2 ? PJ_WKT2_2019 : PJ_WKT1_GDAL, options);
  std::string out = text ? text : "";
  proj_destroy(pj);
  proj_context_destroy(ctx);
  if (out.empty()) throw std::runtime_error("PROJ gave no WKT for '" + crs + "'");
  return out;
}

Georeferencer::Georeferencer(const formats::Georeference& g) : present_(g.present) {
  if (!present_) return;
  if (!(std::abs(g.lat_deg) <= 84.0) || !(std::abs(g.lon_deg) <= 180.0) || !std::isfinite(g.h_m) ||
      !std::isfinite(g.heading_deg)) {
    throw std::invalid_argument(
        "georeference: origin outside the UTM domain (|lat| <= 84, |lon| <= 180) or not finite");
  }
  crs_ = ParseUtmEpsg(g.crs);
  impl_ = std::make_unique<Impl>();
  impl_->local = GeographicLib::LocalCartesian(g.lat_deg, g.lon_deg, g.h_m,
                                               GeographicLib::Geocentric::WGS84());
  // The map x axis points at azimuth `heading` (clockwise from north), i.e. at the ENU angle
  // 90° − heading counter-clockwise from east.
  const double a = (90.0 - g.heading_deg) * kDeg;
  enu_from_map_.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Georeferencer::~Georeferencer() = default;

Eigen::Vector3d Georeferencer::Geodetic(const Eigen::Vector3d& p_map) const {
  if (!present_) throw std::logic_error("Geodetic() without a georeference");
  const Eigen::Vector3d enu = enu_from_map_ * p_map;
  double lat = 0, lon = 0, h = 0;
  impl_->local.Reverse(enu.x(), enu.y(), enu.z(), lat, lon, h);
  return {lat, lon, h};
}

Eigen::Vector3d Georeferencer::Apply(const Eigen::Vector3d& p_map) const {
  if (!present_) return p_map;
  const Eigen::Vector3d geo = Geodetic(p_map);
  int zone = 0;
  bool north = true;
  double x = 0, y = 0;
  // setzone forces the CRS's zone even near a zone border (UTMUPS allows the usual overlap).
  GeographicLib::UTMUPS::Forward(geo.x(), geo.y(), zone, north, x, y, crs_.zone);
  if (north != crs_.north) {
    throw std::runtime_error("georeference: a point falls in the other hemisphere than EPSG:" +
                             std::to_string(crs_.epsg));
  }
  return {x, y, geo.z()};
}

std::vector<Eigen::Vector3d> Georeferencer::ApplyAll(
    const std::vector<Eigen::Vector3d>& p_map) const {
  std::vector<Eigen::Vector3d> out(p_map.size());
  std::string error;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(p_map.size()); ++i) {
    try {
      out[static_cast<size_t>(i)] = Apply(p_map[static_cast<size_t>(i)]);
    } catch (const std::exception& e) {
#pragma omp critical
      error = e.what();
    }
  }
  if (!error.empty()) throw std::runtime_error(error);
  return out;
}

}  // namespace hm::exporter
