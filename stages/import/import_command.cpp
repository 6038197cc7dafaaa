// `hybridmap import`: the command line around ImportSession (config resolution, flags, exit
// codes: 0 ok, 1 bad recording or write error, 2 usage or config error).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <regex>

#include "formats/error.h"
#include "stages/common/cli.h"
#include "stages/common/stage.h"
#include "stages/import/import.h"

namespace hm::importer {

int RunImport(int argc, char** argv) {
  CLI::App app(
      "Turn field recordings (ROS 1 or ROS 2 bags from livox_ros_driver2, a gimbal's JointState, a "
      "camera) into a raw session folder v1 that ingest accepts (docs/import.md)",
      "hybridmap import");
  ImportRequest req;
  std::vector<std::string> stations, configs, sets;
  app.add_option("--bag", req.run_bag,
                 "Bag of the mobile run (LiDAR, IMU, camera): a ROS 1 .bag, or a ROS 2 bag "
                 "directory (metadata.yaml + .db3) or .db3 file")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--station", stations,
                 "SID=STATION.bag: one bag per station (LiDAR, gimbal JointState, camera); "
                 "repeatable");
  app.add_option("--rig", req.rig_yaml,
                 "YAML with the rig: section of session.yaml (optionally roi, georeference, "
                 "calibration, session_id, site, recorded_at)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", req.out, "Session folder to create (must not exist, or be empty)")
      ->required();
  app.add_option("--config", configs, "YAML config file(s) with an import: section")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "Override one key: key=value or import.key=value");
  ImportOptions opt;
  std::string footer;
  try {
    footer = "\n" + OptionsHelp("import", &opt);
  } catch (const std::exception& e) {
    std::cerr << "import: broken embedded configuration: " << e.what() << "\n";
    return 1;
  }
  app.footer(footer +
             "\nExit codes: 0 ok, 1 bad recording (the error names the bag, topic and message) "
             "or write error; nothing is left at --out, 2 usage or config error.\n");
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  for (const auto& s : stations) {
    const size_t eq = s.find('=');
    const std::string sid = s.substr(0, eq);
    if (eq == std::string::npos || !std::regex_match(sid, std::regex("[A-Za-z0-9._-]+")) ||
        eq + 1 == s.size()) {
      std::cerr << "import: --station '" << s
                << "': expected SID=STATION.bag (SID: letters, digits, '.', '_', '-')\n";
      return 2;
    }
    for (const auto& [other, bag] : req.stations) {
      if (other == sid) {
        std::cerr << "import: --station " << sid << " given twice\n";
        return 2;
      }
    }
    req.stations.emplace_back(sid, s.substr(eq + 1));
  }
  try {
    BindOptions("import", ResolveSection("import", configs, sets), &opt);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  auto log = MakeStageLogger("import", "", false);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const ImportResult r = ImportSession(req, opt, log.get());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log->info(
        "session '{}' -> {}: {} frames, {} points ({} noise dropped), {} IMU samples, {} "
        "images; {} stations, {} gimbal states, {} station images; {:.1f} MB of bag in {:.2f} s "
        "({:.1f} MB/s)",
        r.session_id, req.out, r.frames, r.points, r.dropped_noise, r.imu_samples, r.images,
        r.stations, r.scans, r.station_images, r.bag_bytes / 1e6, s,
        s > 0 ? r.bag_bytes / 1e6 / s : 0.0);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace hm::importer
