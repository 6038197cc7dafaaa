#include "stages/import/gimbal_states.h"

#include <cmath>

namespace hm::importer {
namespace {

double WrapPi(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

std::vector<GimbalState> SplitGimbalStates(const std::vector<JointSample>& samples,
                                           double tolerance_rad, double min_duration_s) {
  std::vector<GimbalState> out;
  size_t i = 0;
  while (i < samples.size()) {
    const JointSample& first = samples[i];
    size_t j = i + 1;
    while (j < samples.size() &&
           std::abs(WrapPi(samples[j].yaw_rad - first.yaw_rad)) <= tolerance_rad &&
           std::abs(samples[j].pitch_rad - first.pitch_rad) <= tolerance_rad) {
      ++j;
    }
    const JointSample& last = samples[j - 1];
    if (last.stamp - first.stamp >= min_duration_s) {
      GimbalState s;
      s.stamp_start = first.stamp;
      s.stamp_end = last.stamp;
      s.first = i;
      s.samples = j - i;
      // Means about the first sample, so a yaw near ±π does not average to 0 and a constant
      // reading comes back bit for bit.
      double dyaw = 0, dpitch = 0;
      for (size_t k = i; k < j; ++k) {
        dyaw += WrapPi(samples[k].yaw_rad - first.yaw_rad);
        dpitch += samples[k].pitch_rad - first.pitch_rad;
      }
      s.yaw_deg = WrapPi(first.yaw_rad + dyaw / double(s.samples)) * 180 / M_PI;
      s.pitch_deg = (first.pitch_rad + dpitch / double(s.samples)) * 180 / M_PI;
      out.push_back(s);
    }
    i = j;
  }
  return out;
}

}  // namespace hm::importer
