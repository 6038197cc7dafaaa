// The planes every map is measured on and the points measured for accuracy: the selections the
// figures of metrics.json rest on. Pure: clouds in, tables out.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "stages/metrics/metrics.h"

namespace hm::metrics {

PlaneTable MeasurePlanes(const std::vector<const Points*>& maps, const Points& tls,
                         const Points& reference, const MetricsOptions& o) {
  PlaneTable t;
  t.centres = PlaneCentres(reference, o);
  for (const Points* m : maps) t.thickness.push_back(PlaneThickness(*m, t.centres, o));
  // Surface accuracy on the same planes (where the map puts the surface, noise averaged).
  if (!tls.empty()) {
    for (const Points* m : maps) t.offset.push_back(PlaneOffsets(*m, tls, t.centres, o));
  }
  t.common_thickness.resize(maps.size());
  t.common_offset_abs.resize(t.offset.size());
  for (size_t i = 0; i < t.centres.size(); ++i) {
    bool all = true;
    for (const auto& th : t.thickness) all = all && std::isfinite(th[i]);
    if (!all) continue;  // the same planes for every map
    t.common.push_back(i);
    for (size_t k = 0; k < maps.size(); ++k) t.common_thickness[k].push_back(t.thickness[k][i]);
    for (size_t k = 0; k < t.offset.size(); ++k) {
      t.common_offset_abs[k].push_back(std::abs(t.offset[k][i]));
    }
  }
  return t;
}

std::string PlanesCsv(const std::vector<std::string>& names, const PlaneTable& t) {
  std::ostringstream planes;
  planes << "x_m,y_m,z_m";
  for (const auto& n : names) planes << "," << n << "_thickness_mm";
  for (size_t k = 0; k < t.offset.size(); ++k) planes << "," << names[k] << "_offset_mm";
  planes << "\n";
  for (size_t i : t.common) {
    planes << t.centres[i].x() << "," << t.centres[i].y() << "," << t.centres[i].z();
    for (const auto& th : t.thickness) planes << "," << 1000 * th[i];
    for (const auto& off : t.offset) planes << "," << 1000 * off[i];
    planes << "\n";
  }
  return planes.str();
}

Points EveryKth(const Points& points, int max_points, size_t* stride) {
  *stride = max_points > 0
                ? std::max<size_t>(1, (points.size() + size_t(max_points) - 1) / size_t(max_points))
                : 1;
  Points out;
  for (size_t i = 0; i < points.size(); i += *stride) out.push_back(points[i]);
  return out;
}

}  // namespace hm::metrics
