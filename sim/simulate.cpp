#include "sim/simulate.h"

#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "formats/error.h"
#include "sim/config.h"
#include "sim/lidar.h"
#include "sim/mobile_reuse.h"
#include "sim/session_bags.h"
#include "sim/session_sim.h"
#include "sim/stations.h"
#include "stages/common/cli.h"

namespace hm::sim {
namespace {

namespace fs = std::filesystem;

std::string KeysHelp() {
  YAML::Node resolved;
  std::vector<OptionSpec> specs;
  BindSimOptions(ResolveSimConfig("tiny", {}, {}), &resolved, &specs);
  // Defaults come from configs/simulate.yaml; presets override a few (listed below).
  const YAML::Node base = YAML::Load(EmbeddedConfigs().at("simulate.yaml"))["simulate"];
  std::ostringstream s;
  s << "\nConfig keys (--set sub.key=value; defaults from configs/simulate.yaml):\n";
  for (const auto& sp : specs) {
    const size_t dot = sp.key.find('.');
    YAML::Emitter e;
    e << YAML::Flow << base[sp.key.substr(0, dot)][sp.key.substr(dot + 1)];
    s << "  " << sp.key << "  (" << sp.type << (sp.unit.empty() ? "" : ", " + sp.unit) << ") "
      << sp.doc << " [default: " << e.c_str() << "]"
      << (sp.range_text.empty() ? "" : " " + sp.range_text) << "\n";
  }
  s << "\nPresets override (configs/presets/sim-<name>.yaml):\n";
  for (const auto& name : PresetNames()) {
    const YAML::Node p =
        YAML::Load(EmbeddedConfigs().at("presets/sim-" + name + ".yaml"))["simulate"];
    s << "  " << name << ":";
    for (auto it = p.begin(); it != p.end(); ++it) {
      for (auto kv = it->second.begin(); kv != it->second.end(); ++kv) {
        YAML::Emitter e;
        e << YAML::Flow << kv->second;
        s << " " << it->first.Scalar() << "." << kv->first.Scalar() << "=" << e.c_str();
      }
    }
    s << "\n";
  }
  return s.str();
}

bool EmptyOrAbsent(const fs::path& p) {
  if (!fs::exists(p)) return true;
  return fs::is_directory(p) && fs::is_empty(p);
}

}  // namespace

int RunSimulate(int argc, char** argv) {
  CLI::App app{
      "Simulate a complete raw session (mobile run, stations, TLS) with ground truth in "
      "<out>/truth/. Deterministic for a seed.",
      "simulate"};
  std::string preset = "tiny", out, stations_file, mobile_from;
  unsigned long long seed = 1;
  int threads = 0;
  std::vector<std::string> sets, configs;
  app.add_option("--preset", preset, "scene size and sensor set-up: tiny | demo | full")
      ->capture_default_str();
  app.add_option("--seed", seed, "master random seed (same seed, same files)")
      ->capture_default_str();
  bool coverage = false;
  app.add_option("--out", out, "session folder to create; must not exist or be empty (required)");
  app.add_flag("--coverage", coverage,
               "print the scan pattern's FoV coverage vs integration time as CSV (for the "
               "lidar.* options as resolved) and exit; sim/plot_coverage.py draws it");
  app.add_option("--set", sets, "override one config key, sub.key=value (repeatable)");
  app.add_option("--config", configs, "YAML file with a 'simulate:' section (repeatable)");
  app.add_option(
      "--stations", stations_file,
      "viewpoint list (map frame): viewpoints: [{id?, x [m], y [m], z [m], yaw_deg [deg]}]; "
      "default: station.count stations placed in the ROI");
  app.add_option("--mobile-from", mobile_from,
                 "take the mobile run (frames, IMU, mobile images, true trajectory; hard links "
                 "when possible) from this earlier simulation instead of simulating it again: "
                 "it must have the same --seed, --preset and options apart from station.* and "
                 "tls.*, and no stations (station.count=0 tls.count=0); the files are the same "
                 "bytes a full simulation would write");
  std::string bag_dir, bag_lidar = "custom";
  app.add_option("--bag", bag_dir,
                 "also write the raw recordings as ROS 1 bags into this folder (must not exist "
                 "or be empty): run.bag, station_<sid>.bag, rig.yaml, import.yaml for "
                 "`hybridmap import` (docs/import.md)");
  app.add_option("--bag-lidar", bag_lidar,
                 "LiDAR messages of --bag: custom (livox_ros_driver2/CustomMsg) | pointcloud2")
      ->check(CLI::IsMember({"custom", "pointcloud2"}))
      ->capture_default_str();
  app.add_option("--threads", threads,
                 "OpenMP threads; 0 = all cores (results do not depend on it)")
      ->capture_default_str();
  try {
    app.footer(KeysHelp());
  } catch (const std::exception& e) {
    std::cerr << "simulate: broken embedded configuration: " << e.what() << "\n";
    return 1;
  }
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  SimOptions o;
  YAML::Node resolved;
  std::vector<Viewpoint> vps;
  try {
    o = BindSimOptions(ResolveSimConfig(preset, configs, sets), &resolved);
    o.preset = preset;
    o.seed = seed;
    if (!stations_file.empty()) vps = ReadViewpoints(stations_file);
    PrepareScenario(o, stations_file.empty() ? nullptr : &vps);  // fails before any output
    if (!mobile_from.empty()) CheckMobileSource(mobile_from, seed, preset, resolved);
  } catch (const std::invalid_argument& e) {
    spdlog::error("simulate: {}", e.what());
    return 2;
  } catch (const ConfigError& e) {
    spdlog::error("simulate: {}", e.what());
    return 2;
  } catch (const formats::FormatError& e) {
    spdlog::error("simulate: --stations: {}", e.what());
    return 2;
  }
  if (coverage) {
    // Cells of 1°, 0.5° and 0.25° (azimuth × elevation) over 0.1–5 s.
    std::cout << "seconds,cells_1deg,cells_0.5deg,cells_0.25deg\n";
    for (double t : {0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0}) {
      std::cout << t << "," << PatternCoverage(o.lidar, t, 1.0) << ","
                << PatternCoverage(o.lidar, t, 0.5) << "," << PatternCoverage(o.lidar, t, 0.25)
                << "\n";
    }
    return 0;
  }
  if (out.empty()) {
    spdlog::error("simulate: --out is required (see --help)");
    return 2;
  }
  const fs::path dest(out);
  if (!bag_dir.empty() && !EmptyOrAbsent(bag_dir)) {
    spdlog::error("simulate: --bag {}: exists and is not an empty folder", bag_dir);
    return 2;
  }
  if (!EmptyOrAbsent(dest)) {
    spdlog::error("simulate: --out {}: exists and is not an empty folder; refusing to overwrite",
                  out);
    return 2;
  }
  if (threads > 0) omp_set_num_threads(threads);
  // Everything goes to a sibling temp folder, renamed into place at the end: a failed or
  // interrupted run leaves no session that looks complete.
  const fs::path tmp =
      dest.parent_path() / (dest.filename().string() + ".tmp-" + std::to_string(::getpid()));
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  try {
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    spdlog::info("simulate: preset {} seed {} -> {}", preset, seed, out);
    const SimSummary sum = SimulateSession(
        o, stations_file.empty() ? nullptr : &vps, resolved, tmp.string(),
        [&](const std::string& m) { spdlog::info("[{:7.1f} s] {}", elapsed(), m); }, mobile_from);
    if (!bag_dir.empty()) {
      WriteBagFolder(tmp.string(), bag_dir, bag_lidar,
                     [&](const std::string& m) { spdlog::info("[{:7.1f} s] {}", elapsed(), m); });
    }
    if (fs::exists(dest)) fs::remove(dest);  // an empty folder
    fs::rename(tmp, dest);
    spdlog::info("simulate: done in {:.1f} s: {} frames, {} stations, {} TLS points -> {}",
                 elapsed(), sum.frames, sum.stations, sum.tls_points, out);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    spdlog::error("simulate: {}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace hm::sim
