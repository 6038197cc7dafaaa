// W/ingest/index.json: the canonical view of a validated session that every later stage reads
// instead of the raw folder's CSVs. Payload files (PCD, images, TLS scans) stay in the raw
// folder and are referenced by absolute path; their hashes are in W/ingest/manifest.json.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hm::formats {

struct IndexedFrame {
  long long id = 0;
  double stamp = 0;  // session clock [s]
  std::string path;  // absolute path of the PCD
  long long points = 0;
  double t_min = 0, t_max = 0;  // per-point time range [s]
};

struct IndexedImage {
  double stamp = 0;
  std::string path;
  double exposure_us = 0;
};

struct IndexedScan {
  int state = 0;
  double pitch_deg = 0, yaw_deg = 0;
  double stamp_start = 0, stamp_end = 0;
  std::string path;
  long long points = 0;
};

struct IndexedStationImage {
  int state = 0;
  std::string path;
  double exposure_us = 0;
};

struct IndexedStation {
  std::string id;
  bool has_pose = false;
  Eigen::Isometry3d map_from_base = Eigen::Isometry3d::Identity();
  std::vector<IndexedScan> scans;
  std::vector<IndexedStationImage> images;
};

struct IndexedTls {
  bool present = false;
  std::string yaml_path;                // absolute path of tls/tls.yaml
  std::vector<std::string> scan_paths;  // absolute
  std::vector<std::string> scan_formats;
};

struct SessionIndex {
  std::string session_root;  // absolute path of the raw folder
  std::string session_yaml;  // W/ingest/session.yaml (canonical)
  std::string imu_csv;       // W/ingest/imu.csv (accelerations in m/s²)
  std::vector<IndexedFrame> frames;
  std::vector<IndexedImage> images;
  std::vector<IndexedStation> stations;
  IndexedTls tls;
  bool has_truth = false;
  std::string truth_dir;  // absolute, when has_truth
};

nlohmann::json SessionIndexToJson(const SessionIndex& s);
SessionIndex SessionIndexFromJson(const nlohmann::json& j, const std::string& file);
void WriteSessionIndex(const std::string& path, const SessionIndex& s);
SessionIndex ReadSessionIndex(const std::string& path);

}  // namespace hm::formats
