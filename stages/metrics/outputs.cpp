#include "stages/metrics/outputs.h"

#include <algorithm>
#include <cmath>

namespace hm::metrics {

nlohmann::json StatsJson(const Stats& s, double unit) {
  return {{"n", s.n},
          {"mean", unit * s.mean},
          {"mean_abs", unit * s.mean_abs},
          {"sigma", unit * s.sigma},
          {"rmse", unit * s.rmse},
          {"min", unit * s.min},
          {"q1", unit * s.q1},
          {"median", unit * s.median},
          {"q3", unit * s.q3},
          {"p90", unit * s.p90},
          {"p95", unit * s.p95},
          {"max", unit * s.max}};
}

// Accuracy of one map against one point reference: inside-overlap statistics in mm.
nlohmann::json AccuracyJson(const Accuracy& a, std::ostringstream* csv, const std::string& tag) {
  std::vector<double> c2c, p2p, ax[3];
  size_t inside = 0;
  for (size_t i = 0; i < a.c2c.size(); ++i) {
    if (!a.inside[i]) continue;
    ++inside;
    c2c.push_back(a.c2c[i]);
    p2p.push_back(a.point_to_plane[i]);
    for (int k = 0; k < 3; ++k) ax[k].push_back(a.c2c_axis[i](k));
  }
  const Stats sc = Summarize(c2c), sp = Summarize(p2p);
  nlohmann::json j;
  j["points"] = a.c2c.size();
  j["inside"] = inside;
  j["overlap"] = a.c2c.empty() ? 0.0 : double(inside) / double(a.c2c.size());
  j["c2c_mm"] = StatsJson(sc, 1000);
  j["point_to_plane_mm"] = StatsJson(sp, 1000);
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) j["c2c_axis_mm"][names[k]] = StatsJson(Summarize(ax[k]), 1000);
  *csv << tag << ",c2c," << sc.n << "," << 1000 * sc.mean << "," << 1000 * sc.sigma << ","
       << 1000 * sc.rmse << "," << 1000 * sc.p95 << "\n";
  *csv << tag << ",point_to_plane_abs," << sp.n << "," << 1000 * sp.mean_abs << ","
       << 1000 * sp.sigma << "," << 1000 * sp.rmse << ","
       << 1000 * Summarize([&] {
                   std::vector<double> v;
                   for (double x : p2p) v.push_back(std::abs(x));
                   return v;
                 }())
                     .p95
       << "\n";
  return j;
}

nlohmann::json TruthMeshJson(std::vector<double> sd, double max_distance_m, const std::string& map,
                             std::ostringstream* csv) {
  sd.erase(
      std::remove_if(sd.begin(), sd.end(), [&](double x) { return std::abs(x) > max_distance_m; }),
      sd.end());
  std::vector<double> d(sd.size());
  std::transform(sd.begin(), sd.end(), d.begin(), [](double x) { return std::abs(x); });
  const Stats s = Summarize(d), ss = Summarize(sd);
  *csv << map << ",truth_mesh,distance," << s.n << "," << 1000 * s.mean << "," << 1000 * s.sigma
       << "," << 1000 * s.rmse << "," << 1000 * s.p95 << "\n";
  *csv << map << ",truth_mesh,signed_distance," << ss.n << "," << 1000 * ss.mean << ","
       << 1000 * ss.sigma << "," << 1000 * ss.rmse << "," << 1000 * ss.p95 << "\n";
  return {{"inside", s.n},
          {"distance_mm", StatsJson(s, 1000)},
          {"signed_distance_mm", StatsJson(ss, 1000)}};
}

}  // namespace hm::metrics
