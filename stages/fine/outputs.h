// Output writers of the fine stage (W/fine/) and the pose errors against the simulator's truth.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stages/fine/fine.h"

namespace hm::fine {

// stations.yaml in the schema of truth/stations.yaml (FRAMES.md).
void WriteStationsYaml(const std::string& path, const std::vector<StationIn>& stations,
                       const std::vector<ScanIn>& scans, const FineResult& r);
// One row per edge of the last round: measurement quality, residual after the solve, verdict.
void WriteEdgesCsv(const std::string& path, const std::vector<StationIn>& stations,
                   const std::vector<ScanIn>& scans, const std::vector<Edge>& edges);
// Top view of a horizontal slice of the registered clouds, coloured by scan.
void WriteSliceSvg(const std::string& path, const std::string& title,
                   const std::vector<ScanIn>& scans, const std::vector<Eigen::Isometry3d>& poses,
                   double z, double thickness);
// Each scan's and station's pose error against truth/stations.yaml [deg, mm], and maxima.
nlohmann::json PoseErrors(const std::string& truth_path, const std::vector<StationIn>& stations,
                          const std::vector<ScanIn>& scans, const FineResult& r);

}  // namespace hm::fine
