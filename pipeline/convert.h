// `hybridmap convert IN OUT`: any point cloud we read to any we write, chosen by extension
// (PDAL-translate-like). Every format is one row of CloudFormats(): a reader and/or a writer
// of the common cloud below, so a new format is one include and one row.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "formats/point_cloud.h"
#include "stages/common/options.h"

namespace hm::pipeline {

struct ConvertOptions : StageOptions {
  double las_scale_m;           // LAS coordinate step [m]
  double e57_resolution_m;      // E57 ScaledInteger coordinate step [m]
  double draco_max_error_m;     // Draco position error bound [m]
  int draco_compression_level;  // Draco 0 (fastest) .. 10 (smallest) [-]
  int laz_chunk_points;         // points per LAZ chunk [points]

  void Bind(OptionBinder& b) override;
};

// The common cloud between a reader and a writer: xyz (float64, the file's frame) and, when
// the input has them, fields intensity (0..1), red, green, blue (uint16 0..65535) and time
// (float64 seconds); nothing else.
struct CloudFormat {
  std::string extension;  // lower case with the dot: ".e57"
  std::string name;       // for --help and messages: "E57 (ASTM E2807)"
  // Reads a file into the common cloud; `notes` gets what should be logged once. Empty = this
  // format is not read.
  std::function<formats::PointCloud(const std::string& path, std::vector<std::string>* notes)> read;
  // Writes the common cloud atomically. Empty = this format is not written.
  std::function<void(const std::string& path, const formats::PointCloud& cloud,
                     const ConvertOptions& options)>
      write;
};

const std::vector<CloudFormat>& CloudFormats();

// Maps any reader's fields to the common cloud: integer intensities are divided by their
// type's maximum, 8-bit colour is scaled by 257 (16-bit kept), float colour in 0..1 by 65535,
// PCD's packed float "rgb" unpacked; time from "time", "gps_time", "t" or "timestamp".
formats::PointCloud CommonCloud(const formats::PointCloud& in);

int RunConvert(int argc, char** argv);

}  // namespace hm::pipeline
