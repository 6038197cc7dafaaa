// calibrate's file outputs: images (PNG through OpenCV, written atomically), overlays of the
// LiDAR edge points, cost-vs-parameter curves (CSV + SVG) and the colorized stitched cloud.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "stages/calibrate/core.h"
#include "stages/calibrate/coverage.h"
#include "stages/calibrate/solver.h"

namespace hm::calibrate {

// Reads a PNG/JPEG as it is: grey or BGR (an alpha channel dropped), 8 or 16 bits; throws
// std::runtime_error naming the file.
Frame ReadImage(const std::string& path);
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

// calibration.yaml's `coverage:` node: the cells, their counts and shares, the covered
// elevation band and, below `min_share`, `warning`.
YAML::Node CoverageYaml(const RingCoverage& c, int min_points, double min_share,
                        const std::string& warning);
// The fused image (grey, dimmed) with each ring pixel tinted by its cell (`cal` unprojects
// it): green where the LiDAR edge points cover the ring, red where they do not; cell borders
// dark.
Image8 CoverageImage(const Image8& fused, const RingCoverage& c, const formats::Calibration& cal);

}  // namespace hm::calibrate
