// calibrate's file outputs: images (PNG through OpenCV, written atomically), overlays of the
// LiDAR edge points, cost-vs-parameter curves (CSV + SVG) and the colorized stitched cloud.
#pragma once

#include <string>
#include <vector>

#include "stages/calibrate/core.h"
#include "stages/calibrate/solver.h"

namespace hm::calibrate {

// Reads a PNG/JPEG as 8-bit BGR; throws std::runtime_error naming the file.
Image8 ReadImage(const std::string& path);
// Encodes as PNG and writes it atomically.
void WritePng(const std::string& path, const Image8& image);
// The fused image (grey, dimmed) with each point of P drawn where `cal` projects it.
Image8 Overlay(const Image8& fused, const Image8& camera_edges,
               const std::vector<Eigen::Vector3d>& points, const formats::Calibration& cal);
// One CSV (parameter, unit, offset, cost) and one SVG (six panels) for the curves.
void WriteCurves(const std::string& csv_path, const std::string& svg_path,
                 const std::vector<CostCurve>& curves, double bandwidth_px);
// Binary PLY of the points that project into the ring, coloured from the fused image (bilinear)
// through `cal`; returns the number of points written.
size_t WriteColoredCloud(const std::string& path, const std::vector<Eigen::Vector3f>& xyz,
                         const Image8& fused, const formats::Calibration& cal);

}  // namespace hm::calibrate
