// stations.yaml: per station its base pose and, per gimbal state, the gimbal angles and the
// LiDAR's pose (FRAMES.md schema). The simulator writes the truth (S/truth/stations.yaml), fine
// its estimate (W/fine/stations.yaml); calibrate, fine, export, the report and the tests read
// them. One reader and one writer:
//
//   stations:
//     - id: S01
//       map_from_base: {matrix: [16 numbers, row-major]}
//       states:
//         - state: 0
//           pitch_deg: 1.5             # gimbal pitch [deg]
//           yaw_deg: -0.3              # gimbal yaw [deg]
//           map_from_lidar: {matrix: [16]}
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hm::formats {

struct StationStatePose {
  int state = 0;         // gimbal state index (scans.csv's state)
  double pitch_deg = 0;  // gimbal pitch [deg]
  double yaw_deg = 0;    // gimbal yaw [deg]
  Eigen::Isometry3d map_from_lidar = Eigen::Isometry3d::Identity();
  int line = 0;  // source line of the entry when read (0: unknown or written)
};

struct StationPoses {
  std::string id;
  Eigen::Isometry3d map_from_base = Eigen::Isometry3d::Identity();
  std::vector<StationStatePose> states;  // in file order
  int line = 0;                          // source line of the entry when read
};

// Reads stations.yaml. Throws FormatError naming the file, the line and the field
// ("stations[1].states[0].map_from_lidar: missing") for a missing or malformed entry, a
// duplicate station id or a duplicate state of one station. `states` may be an empty list.
std::vector<StationPoses> ReadStations(const std::string& path);
// Same, from text (`path` names the file in messages).
std::vector<StationPoses> ParseStations(const std::string& text, const std::string& path);

// The file's text (numbers in their shortest exact form) and its atomic writer.
std::string StationsToString(const std::vector<StationPoses>& stations);
void WriteStations(const std::string& path, const std::vector<StationPoses>& stations);

// The station `id` of `stations`, or nullptr.
const StationPoses* FindStation(const std::vector<StationPoses>& stations, const std::string& id);

}  // namespace hm::formats
