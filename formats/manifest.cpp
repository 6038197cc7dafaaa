#include "formats/manifest.h"

#include <filesystem>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/sha256.h"

namespace hm::formats {
namespace fs = std::filesystem;

FileEntry DescribeFile(const std::string& path) {
  FileEntry e;
  e.path = path;
  std::error_code ec;
  auto size = fs::file_size(path, ec);
  if (ec) throw FormatError(path, 0, "cannot stat file: " + ec.message());
  e.size = static_cast<long long>(size);
  e.sha256 = Sha256File(path);
  return e;
}

std::vector<FileEntry> DescribeFiles(const std::vector<std::string>& paths) {
  std::vector<FileEntry> out(paths.size());
  std::vector<std::string> errors(paths.size());
#pragma omp parallel for schedule(dynamic)
  for (long i = 0; i < long(paths.size()); ++i) {
    try {
      out[i] = DescribeFile(paths[i]);
    } catch (const std::exception& ex) {
      errors[i] = ex.what();
    }
  }
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!errors[i].empty()) throw FormatError(paths[i], 0, errors[i]);
  }
  return out;
}

namespace {
nlohmann::json EntriesToJson(const std::vector<FileEntry>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& e : v) a.push_back({{"path", e.path}, {"size", e.size}, {"sha256", e.sha256}});
  return a;
}
std::vector<FileEntry> EntriesFromJson(const nlohmann::json& a) {
  std::vector<FileEntry> v;
  for (const auto& e : a) {
    v.push_back(FileEntry{e.at("path").get<std::string>(), e.at("size").get<long long>(),
                          e.at("sha256").get<std::string>()});
  }
  return v;
}
}  // namespace

nlohmann::json ManifestToJson(const Manifest& m) {
  nlohmann::json j;
  j["stage"] = m.stage;
  j["stage_version"] = m.stage_version;
  j["software_version"] = m.software_version;
  j["status"] = m.status;
  j["config_hash"] = m.config_hash;
  j["inputs"] = EntriesToJson(m.inputs);
  j["outputs"] = EntriesToJson(m.outputs);
  j["started_at"] = m.started_at;
  j["finished_at"] = m.finished_at;
  j["wall_time_s"] = m.wall_time_s;
  j["peak_rss_mb"] = m.peak_rss_mb;
  j["metrics"] = m.metrics;
  return j;
}

Manifest ManifestFromJson(const nlohmann::json& j, const std::string& file) {
  try {
    Manifest m;
    m.stage = j.at("stage").get<std::string>();
    m.stage_version = j.at("stage_version").get<int>();
    m.software_version = j.at("software_version").get<std::string>();
    m.status = j.at("status").get<std::string>();
    m.config_hash = j.at("config_hash").get<std::string>();
    m.inputs = EntriesFromJson(j.at("inputs"));
    m.outputs = EntriesFromJson(j.at("outputs"));
    m.started_at = j.at("started_at").get<std::string>();
    m.finished_at = j.at("finished_at").get<std::string>();
    m.wall_time_s = j.at("wall_time_s").get<double>();
    m.peak_rss_mb = j.at("peak_rss_mb").get<double>();
    m.metrics = j.at("metrics");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(file, 0, std::string("bad manifest: ") + e.what());
  }
}

void WriteManifest(const std::string& path, const Manifest& m) {
  WriteFileAtomic(path, ManifestToJson(m).dump(2) + "\n");
}

Manifest ReadManifest(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path, 0, std::string("JSON syntax error: ") + e.what());
  }
  return ManifestFromJson(j, path);
}

}  // namespace hm::formats
