// Splitting a station recording into stable gimbal states from its encoder samples. No I/O.
#pragma once

#include <cstddef>
#include <vector>

namespace hm::importer {

struct JointSample {
  double stamp = 0;      // [s]
  double yaw_rad = 0;    // [rad]
  double pitch_rad = 0;  // [rad]
};

struct GimbalState {
  double stamp_start = 0, stamp_end = 0;  // first and last sample of the state [s]
  double yaw_deg = 0, pitch_deg = 0;      // mean encoder angles over the state [deg]
  size_t first = 0;                       // index of the state's first sample in the input
  size_t samples = 0;                     // samples first … first + samples − 1
};

// A state is a maximal run of consecutive samples whose yaw and pitch both stay within
// tolerance_rad of the run's first sample (yaw differences wrapped to ±π), kept when it spans
// at least min_duration_s. Samples must be in time order. Returns the states in time order.
std::vector<GimbalState> SplitGimbalStates(const std::vector<JointSample>& samples,
                                           double tolerance_rad, double min_duration_s);

}  // namespace hm::importer
