// calibrate_probe's analysis: image gradients, the perturbation of a calibration, LiDAR edge
// tangents and the per-combination report (bench/calibrate_probe.cpp). Debug tool.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "formats/calibration.h"
#include "stages/calibrate/core.h"

namespace hm::calibrate::probe {

struct Gradient {
  cv::Mat gu, gv;
  Eigen::Vector2d At(const Eigen::Vector2d& q) const {
    const int u = std::clamp(int(std::lround(q.x())), 0, gu.rows - 1);
    const int v = std::clamp(int(std::lround(q.y())), 0, gu.cols - 1);
    return Eigen::Vector2d(gu.at<float>(u, v), gv.at<float>(u, v));
  }
};

Gradient MakeGradient(const Image8& fused, double blur);
formats::Calibration Apply(const formats::Calibration& c, const Eigen::Matrix<double, 8, 1>& d);
bool Proj(const formats::Calibration& c, const Eigen::Vector3d& p, Eigen::Vector2d* uv);
std::vector<Eigen::Vector3d> Tangents(const std::vector<Eigen::Vector3d>& P, double radius);
void Analyze(const std::string& name, const EdgeSet& q, const Gradient& grad,
             const std::vector<Eigen::Vector3d>& P, const formats::Calibration& truth,
             bool orient_pairs);  // orient: pair only edges of matching orientation (PROBE_ORIENT)

}  // namespace hm::calibrate::probe
