// W/<stage>/manifest.json: what a stage read, what it wrote, with which config, how long it
// took and what it measured. Its presence is what Make takes as "stage done", so it is the
// last file a stage writes (atomically).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hm::formats {

struct FileEntry {
  std::string path;    // as given to the stage (absolute or relative to the work dir)
  long long size = 0;  // [bytes]
  std::string sha256;  // lowercase hex
};

struct Manifest {
  std::string stage;
  int stage_version = 1;
  std::string software_version;
  std::string status = "ok";  // "ok" (only ok manifests are written as manifest.json)
  std::vector<FileEntry> inputs;
  std::vector<FileEntry> outputs;
  std::string config_hash;                            // SHA-256 of the resolved config text
  std::string started_at;                             // ISO 8601 UTC
  std::string finished_at;                            // ISO 8601 UTC
  double wall_time_s = 0;                             // [s]
  double peak_rss_mb = 0;                             // [MiB] peak resident set of the process
  nlohmann::json metrics = nlohmann::json::object();  // stage figures, documented per stage
};

// Hashes the file; throws FormatError when it cannot be read.
FileEntry DescribeFile(const std::string& path);
// Hashes many files in parallel (OpenMP), keeping the order.
std::vector<FileEntry> DescribeFiles(const std::vector<std::string>& paths);

nlohmann::json ManifestToJson(const Manifest& m);
Manifest ManifestFromJson(const nlohmann::json& j, const std::string& file);
void WriteManifest(const std::string& path, const Manifest& m);
Manifest ReadManifest(const std::string& path);

}  // namespace hm::formats
