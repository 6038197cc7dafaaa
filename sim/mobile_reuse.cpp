#include "sim/mobile_reuse.h"

#include <filesystem>
#include <stdexcept>

#include "formats/yaml_util.h"

namespace hm::sim {
namespace fs = std::filesystem;
namespace {

// The options that shape the mobile run: everything but the stations and the TLS.
bool MobileRelevant(const std::string& key) { return key != "station" && key != "tls"; }

void LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (ec) fs::copy_file(from, to);  // another file system: copy (throws on failure)
}

}  // namespace

void CheckMobileSource(const std::string& source, unsigned long long seed,
                       const std::string& preset, const YAML::Node& resolved) {
  const std::string file = source + "/truth/sim.yaml";
  if (!fs::exists(file)) {
    throw std::invalid_argument("--mobile-from " + source + ": no " + file +
                                " (not a simulated session)");
  }
  const YAML::Node s = formats::LoadYamlFile(file);
  if (!s["seed"] || s["seed"].as<unsigned long long>() != seed) {
    throw std::invalid_argument(file + ": seed differs from --seed " + std::to_string(seed));
  }
  if (!s["preset"] || s["preset"].as<std::string>() != preset) {
    throw std::invalid_argument(file + ": preset differs from --preset " + preset);
  }
  const YAML::Node& theirs = s["options"];
  if (!theirs || !theirs.IsMap()) throw std::invalid_argument(file + ": no options map");
  // Both ways, so that a key present on one side only is a difference too.
  for (const auto& [a, b] :
       {std::pair<YAML::Node, YAML::Node>{resolved, theirs}, {theirs, resolved}}) {
    for (const auto& kv : a) {
      const std::string key = kv.first.as<std::string>();
      if (!MobileRelevant(key)) continue;
      if (!b[key] || formats::YamlToString(kv.second) != formats::YamlToString(b[key])) {
        throw std::invalid_argument(file + ": options." + key +
                                    " differs from this simulation's; the mobile run would not "
                                    "be the same");
      }
    }
  }
  if (!s["summary"] || s["summary"]["stations"].as<int>(-1) != 0) {
    throw std::invalid_argument(file +
                                ": the source session has stations; simulate it with "
                                "station.count=0 tls.count=0");
  }
}

void ReuseMobileRun(const std::string& source, const std::string& dir, SimSummary* sum) {
  const fs::path src(source), dst(dir);
  fs::create_directories(dst / "lidar/frames");
  fs::create_directories(dst / "camera");
  fs::create_directories(dst / "truth");
  for (const auto& e : fs::directory_iterator(src / "lidar/frames")) {
    LinkOrCopy(e.path(), dst / "lidar/frames" / e.path().filename());
  }
  for (const auto& e : fs::directory_iterator(src / "camera")) {
    LinkOrCopy(e.path(), dst / "camera" / e.path().filename());
  }
  for (const char* f : {"lidar/frames.csv", "imu.csv", "truth/trajectory.tum"}) {
    LinkOrCopy(src / f, dst / f);
  }
  const YAML::Node m = formats::LoadYamlFile(source + "/truth/sim.yaml")["summary"];
  sum->frames = m["frames"].as<int>();
  sum->mobile_images = m["mobile_images"].as<int>();
  sum->imu_samples = m["imu_samples"].as<int>();
  sum->mobile_points = m["mobile_points"].as<long long>();
  sum->mixed_points = m["mixed_points"].as<long long>();
}

}  // namespace hm::sim
