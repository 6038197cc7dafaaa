// scans.e57 of the export stage: the exported cloud as one E57 data3D per stationary scan
// (gimbal state of a station), each with its pose in the output frame (the map, or UTM when
// georeferenced: the georeference's local rigid approximation at the scanner), cartesian
// ScaledInteger coordinates at export.e57_resolution_m, intensity, colour and time.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stages/export/deliverables.h"
#include "stages/export/georef.h"

namespace hm::exporter {

// output_from_scan for a scanner at map_from_lidar: the map pose itself without a
// georeference; with one, the rotation is the polar part of the georeference's Jacobian at the
// scanner (UTM grid convergence and heading) and the origin its image, so that points stored
// as output_from_scan^-1 * (exported point) read back as the exported points exactly.
Eigen::Isometry3d OutputFromScan(const Georeferencer& geo, const Eigen::Isometry3d& map_from_lidar);

// Writes `path` from c.scans (one data3D per entry, the points whose scan_id is its index).
// Returns the deliverables.json entry. Throws on a write error or a point's scan_id without
// a scan.
nlohmann::json WriteScansE57(const std::string& path, const ExportCloud& c, const CrsInfo& crs,
                             double resolution_m, double las_intensity_scale);

}  // namespace hm::exporter
