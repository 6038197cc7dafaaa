// The figures of metrics.json and the rows of accuracy.csv (docs/metrics.md) from the
// measures of metrics.h.
#pragma once

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "stages/metrics/metrics.h"

namespace hm::metrics {

// A Stats as JSON, every value times `unit` (1000: m to mm).
nlohmann::json StatsJson(const Stats& s, double unit);

// Accuracy of one map against one point reference: inside-overlap statistics in mm; appends
// the c2c and point_to_plane_abs rows "<tag>,<measure>,n,mean,sigma,rmse,p95" to `csv`.
nlohmann::json AccuracyJson(const Accuracy& a, std::ostringstream* csv, const std::string& tag);

// Distances to the true mesh (signed, SignedMeshDistances) within max_distance_m: {inside,
// distance_mm, signed_distance_mm}; appends the rows "<map>,truth_mesh,distance|signed_distance,
// n,mean,sigma,rmse,p95" to `csv`.
nlohmann::json TruthMeshJson(std::vector<double> signed_distances, double max_distance_m,
                             const std::string& map, std::ostringstream* csv);

}  // namespace hm::metrics
