// Reusing the mobile run of an earlier simulation. The mobile run (LiDAR frames, IMU, mobile
// images, true trajectory) depends only on the seed and the options outside `station` and
// `tls`: every sensor draws from its own named stream (sim/rng.h). make demo simulates the run
// alone to plan the viewpoints, then the same run again with stations at them; taking the
// first run's files instead gives the same bytes in half the time.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "sim/session_sim.h"

namespace hm::sim {

// Checks that `source` (a simulated session folder) holds the mobile run that `seed`, `preset`
// and `resolved` (every option, as bound) would simulate: its truth/sim.yaml has the same seed,
// preset and options apart from `station` and `tls`, and no station (so that its point counts
// are the mobile run's). Throws std::invalid_argument naming the file and the first differing
// key otherwise.
void CheckMobileSource(const std::string& source, unsigned long long seed,
                       const std::string& preset, const YAML::Node& resolved);

// Puts the mobile-run files of `source` into `dir` (hard links, or copies across file
// systems): lidar/frames/, lidar/frames.csv, imu.csv, camera/ (mobile images and images.csv),
// truth/trajectory.tum; fills the mobile fields of `sum` from the source's summary.
void ReuseMobileRun(const std::string& source, const std::string& dir, SimSummary* sum);

}  // namespace hm::sim
