// The plan's top view as SVG (opens in any browser): coarse map density in grey, reachable
// floor in pale blue, the ROI outline, ROI samples coloured by how many planned scans cover
// them (red 0, orange 1, green 2+), the route and the numbered viewpoints.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "stages/common/cell_raster.h"
#include "stages/plan/plan.h"

namespace hm::plan {

std::string PlanSvg(const PlanInput& in, const PlanResult& r) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : in.points) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  lo.array() -= 0.5;
  hi.array() += 0.5;
  const double scale = 1200.0 / std::max(hi.x() - lo.x(), hi.y() - lo.y());  // [px/m]
  const double w = (hi.x() - lo.x()) * scale, h = (hi.y() - lo.y()) * scale;
  auto X = [&](double x) { return (x - lo.x()) * scale; };
  auto Y = [&](double y) { return (hi.y() - y) * scale; };
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << " " << h << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // Coarse map density per 10 cm cell (ordered map: deterministic output).
  const double cell = 0.1;
  std::map<std::pair<long, long>, int> counts;
  for (const auto& p : in.points) {
    ++counts[{long(std::floor(p.x() / cell)), long(std::floor(p.y() / cell))}];
  }
  int max_count = 1;
  for (const auto& kv : counts) max_count = std::max(max_count, kv.second);
  CellRaster density(lo, hi, cell);
  for (const auto& [key, n] : counts) {
    const auto shade = uint8_t(210 - int(170.0 * std::sqrt(double(n) / max_count)));
    density.Paint((double(key.first) + 0.5) * cell, (double(key.second) + 0.5) * cell, shade, shade,
                  shade);
  }
  s << density.SvgImage(lo.x(), hi.y(), scale);
  // Reachable floor (its own grid: cells of floor.cell_m from floor.min_corner).
  CellRaster floor(lo, hi, r.floor.cell_m, r.floor.min_corner);
  for (size_t c = 0; c < r.floor.reachable.size(); ++c) {
    if (!r.floor.reachable[c]) continue;
    const Eigen::Vector2d q = r.floor.CenterOf(int(c));
    floor.Paint(q.x(), q.y(), 0x6b, 0xae, 0xd6);
  }
  s << floor.SvgImage(lo.x(), hi.y(), scale, 0.35);
  // Coverage heat map of the ROI samples.
  s << "<g stroke=\"none\" fill-opacity=\"0.8\">\n";
  for (size_t k = 0; k < r.samples.size(); ++k) {
    const int t = r.times_covered.empty() ? 0 : r.times_covered[k];
    const char* colour = t == 0 ? "#d62728" : (t == 1 ? "#ff9f1c" : "#2ca02c");
    s << "<circle cx=\"" << X(r.samples[k].p.x()) << "\" cy=\"" << Y(r.samples[k].p.y())
      << "\" r=\"2\" fill=\"" << colour << "\"/>\n";
  }
  s << "</g>\n";
  // ROI outline.
  s << "<polygon fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"3\" stroke-dasharray=\"10,6\" "
       "points=\"";
  for (const auto& p : in.roi.polygon) s << X(p.x()) << "," << Y(p.y()) << " ";
  s << "\"/>\n";
  // Route.
  s << "<g fill=\"none\" stroke=\"#9467bd\" stroke-width=\"3\">\n";
  for (const auto& leg : r.route.legs) {
    s << "<polyline points=\"";
    for (const auto& q : leg) s << X(q.x()) << "," << Y(q.y()) << " ";
    s << "\"/>\n";
  }
  s << "</g>\n";
  s << "<circle cx=\"" << X(r.start.x()) << "\" cy=\"" << Y(r.start.y())
    << "\" r=\"7\" fill=\"#17becf\"><title>start (end of the mobile run)</title></circle>\n";
  for (size_t i = 0; i < r.viewpoints.size(); ++i) {
    const auto& v = r.viewpoints[i];
    s << "<g><title>S" << i + 1 << ": covers " << v.covered << ", gain " << v.gain
      << "</title><circle cx=\"" << X(v.base.x()) << "\" cy=\"" << Y(v.base.y())
      << "\" r=\"12\" fill=\"#1f77b4\"/><text x=\"" << X(v.base.x()) << "\" y=\""
      << Y(v.base.y()) + 5 << "\" font-family=\"sans-serif\" font-size=\"14\" fill=\"white\" "
      << "text-anchor=\"middle\">" << i + 1 << "</text></g>\n";
  }
  // Legend and a 1 m scale bar.
  s << "<g font-family=\"sans-serif\" font-size=\"14\"><text x=\"10\" y=\"20\">"
    << "coverage " << std::setprecision(1) << 100 * r.coverage << " % of " << r.samples.size()
    << " ROI samples, " << r.viewpoints.size() << " viewpoints, route " << r.route.length_m
    << " m (red 0 scans, orange 1, green 2+)</text>"
    << "<line x1=\"10\" y1=\"" << h - 15 << "\" x2=\"" << 10 + scale << "\" y2=\"" << h - 15
    << "\" stroke=\"black\" stroke-width=\"3\"/><text x=\"" << 15 + scale << "\" y=\"" << h - 10
    << "\">1 m</text></g>\n</svg>\n";
  return s.str();
}

}  // namespace hm::plan
