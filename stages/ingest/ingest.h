// ingest: validate a raw session folder (docs/session-format.md) and write the canonical
// working copy W/ingest/ (session.yaml, imu.csv in SI units, index.json, summary.json).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/session.h"
#include "formats/session_index.h"
#include "stages/common/stage.h"

namespace hm::ingest {

struct IngestOptions : StageOptions {
  double max_imu_gap_s;       // largest allowed gap between IMU samples [s]
  double min_imu_rate_hz;     // lowest acceptable median IMU rate [Hz]
  double acc_unit_tolerance;  // allowed relative deviation of median |acc| from 1 g [-]
  double max_frame_gap_s;     // largest allowed gap between LiDAR frames [s]
  double max_point_time_s;    // largest per-point t in a mobile-run frame [s]
  double point_time_slack_s;  // tolerance below 0 / above the scan span for per-point t [s]
  int min_points_per_cloud;   // fewer points in a frame or scan is a problem [-]
  int max_problems_per_file;  // stop listing problems of one file after this many [-]
  bool check_images;          // read every image header (size, 8-bit) [-]

  void Bind(OptionBinder& b) override;
  bool Check(std::string* why) const override;
};

struct SessionReadResult {
  formats::SessionMeta meta;
  formats::SessionIndex index;          // paths absolute; session_yaml/imu_csv left empty
  std::vector<formats::ImuSample> imu;  // as recorded (unit of meta.imu.acc_unit)
  std::vector<std::string> files;       // every raw file read, for the manifest
  nlohmann::json summary;               // counts, ranges, rates, gaps, clock offsets
  // Clouds in another tool's field layout (formats/cloud_fields.h): the adapter writes their
  // mapped copies under W/ingest/mapped/ and points the index at them.
  struct MappedCloud {
    std::string path;  // absolute, raw
    double stamp = 0;  // frame stamp or scan stamp_start [s]
    std::string rule;  // what was mapped
  };
  std::vector<MappedCloud> mapped;
};

// Reads and validates the whole session at `root`; every problem goes into diag (file paths
// in messages are relative to root). Never writes anything.
SessionReadResult ReadSession(const std::string& root, const IngestOptions& opt,
                              formats::Diagnostics* diag, spdlog::logger* log);

// Clouds in another tool's field layout (r->mapped) get mapped copies under W/ingest/mapped/
// (same relative path), which r->index names instead; the raw files stay as they are.
void WriteMappedClouds(const std::string& session, SessionReadResult* r, RunContext& ctx);

// The stage definition for the command table.
const StageDef& IngestStage();

}  // namespace hm::ingest
