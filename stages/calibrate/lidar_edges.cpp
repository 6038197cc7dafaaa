// LiDAR edge points P (section III-A): the stitched cloud projected onto an azimuth/elevation
// image of mean reflectivity, with a depth-consistency test so that points hidden behind the
// nearest surface of a pixel do not blend in; Canny on that image; edge pixels mapped back to
// the mean 3-D point of their consistent returns; uniform sampling in 3-D by a voxel grid.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <unordered_map>

#include "stages/calibrate/core.h"

namespace hm::calibrate {
namespace {

struct PixelIndex {
  int rows, cols;
  // −1 for points too close.
  long Of(const Eigen::Vector3f& p, double min_range, float* range) const {
    const double r = p.norm();
    *range = float(r);
    if (!(r >= min_range)) return -1;
    const double az = std::atan2(double(p.y()), double(p.x()));
    const double el = std::asin(std::clamp(double(p.z()) / r, -1.0, 1.0));
    int c = int(std::floor((az + M_PI) / (2 * M_PI) * cols));
    int rr = int(std::floor((M_PI / 2 - el) / M_PI * rows));
    c = (c % cols + cols) % cols;
    rr = std::clamp(rr, 0, rows - 1);
    return long(rr) * cols + c;
  }
};

// Gaussian blur with azimuth wrap-around (columns are periodic).
cv::Mat BlurWrapped(const cv::Mat& in, double sigma) {
  const int pad = int(std::ceil(4 * sigma)) + 2;
  cv::Mat padded, blurred;
  cv::copyMakeBorder(in, padded, 0, 0, pad, pad, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  return blurred(cv::Rect(pad, 0, in.cols, in.rows)).clone();
}

// True when a nearer surface lies within occlusion_window_px of pixel (r, c): the pixel is the
// far side of a depth step (or a mixed return between the two sides). Only the near side of a
// step is the same 3-D edge from any viewpoint; the far side's edge moves with the parallax.
bool BehindDepthStep(const std::vector<float>& nearest, const LidarEdgeOptions& o, int r, int c) {
  const int w = o.occlusion_window_px;
  if (w <= 0) return false;
  const float here = nearest[size_t(r) * o.cols + c];
  const float limit = here / float(1.0 + o.occlusion_tolerance);
  for (int dr = -w; dr <= w; ++dr) {
    const int rr = r + dr;
    if (rr < 0 || rr >= o.rows) continue;
    for (int dc = -w; dc <= w; ++dc) {
      const int cc = ((c + dc) % o.cols + o.cols) % o.cols;  // azimuth wraps
      if (nearest[size_t(rr) * o.cols + cc] < limit) return true;
    }
  }
  return false;
}

}  // namespace

LidarEdges ExtractLidarEdges(const std::vector<Eigen::Vector3f>& xyz,
                             const std::vector<float>& intensity, const LidarEdgeOptions& o) {
  if (o.rows < 8 || o.cols < 16) throw std::invalid_argument("panorama too small");
  if (xyz.size() != intensity.size()) throw std::invalid_argument("xyz/intensity sizes differ");
  const PixelIndex index{o.rows, o.cols};
  const size_t npx = size_t(o.rows) * o.cols;
  // Pass 1: the nearest range per pixel.
  std::vector<float> nearest(npx, std::numeric_limits<float>::infinity());
  std::vector<long> pix(xyz.size());
  std::vector<float> range(xyz.size());
  for (size_t i = 0; i < xyz.size(); ++i) {
    pix[i] = index.Of(xyz[i], o.min_range_m, &range[i]);
    if (pix[i] >= 0) nearest[size_t(pix[i])] = std::min(nearest[size_t(pix[i])], range[i]);
  }
  // Pass 2: mean reflectivity and position of the returns within the depth band.
  cv::Mat sum_i = cv::Mat::zeros(o.rows, o.cols, CV_32F), count = sum_i.clone();
  std::vector<Eigen::Vector3d> sum_p(npx, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (pix[i] < 0) continue;
    const size_t k = size_t(pix[i]);
    if (range[i] > nearest[k] * (1.0 + o.depth_tolerance)) continue;
    reinterpret_cast<float*>(sum_i.data)[k] += intensity[i];
    reinterpret_cast<float*>(count.data)[k] += 1.f;
    sum_p[k] += xyz[i].cast<double>();
  }
  cv::Mat valid = count > 0;  // 255 where a pixel holds returns
  cv::Mat mean_i, valid_f;
  cv::divide(sum_i, cv::max(count, 1.f), mean_i);
  valid.convertTo(valid_f, CV_32F, 1.0 / 255);
  // Normalized convolution fills the holes between scan lines (and smooths the noise).
  cv::Mat num = BlurWrapped(mean_i.mul(valid_f), o.smooth_px);
  cv::Mat den = BlurWrapped(valid_f, o.smooth_px);
  cv::Mat refl_f;
  cv::divide(num, cv::max(den, 1e-6f), refl_f);
  cv::Mat refl;
  refl_f.convertTo(refl, CV_8U);
  // Canny with the azimuth wrap handled by padding.
  const int pad = 8;
  cv::Mat padded, edges_p;
  cv::copyMakeBorder(refl, padded, 0, 0, pad, pad, cv::BORDER_WRAP);
  cv::Canny(padded, edges_p, o.canny_low, o.canny_high, 3, true);
  cv::Mat edges = edges_p(cv::Rect(pad, 0, o.cols, o.rows)).clone();

  LidarEdges out;
  out.reflectivity.rows = out.edges.rows = o.rows;
  out.reflectivity.cols = out.edges.cols = o.cols;
  out.reflectivity.data.assign(refl.data, refl.data + npx);
  out.edges.data.assign(npx, 0);
  // An edge needs real returns in its pixel and a mostly covered neighbourhood (else it is the
  // border of a hole, not of a surface).
  std::vector<Eigen::Vector3d> candidates;
  for (int r = 0; r < o.rows; ++r) {
    for (int c = 0; c < o.cols; ++c) {
      const size_t k = size_t(r) * o.cols + c;
      if (!edges.at<uint8_t>(r, c) || !valid.at<uint8_t>(r, c) || den.at<float>(r, c) < 0.5f) {
        continue;
      }
      if (BehindDepthStep(nearest, o, r, c)) continue;
      out.edges.data[k] = 255;
      candidates.push_back(sum_p[k] / double(count.at<float>(r, c)));
    }
  }
  out.edge_pixels = int(candidates.size());
  // Uniform 3-D sampling: the candidate nearest each voxel's centre.
  std::unordered_map<int64_t, size_t> voxel;
  auto key = [&](const Eigen::Vector3d& p, Eigen::Vector3d* centre) {
    const Eigen::Vector3d f = (p / o.voxel_m).array().floor();
    *centre = (f.array() + 0.5) * o.voxel_m;
    const int64_t x = int64_t(f.x()) & 0x1fffff, y = int64_t(f.y()) & 0x1fffff;
    const int64_t z = int64_t(f.z()) & 0x1fffff;
    return (x << 42) | (y << 21) | z;
  };
  for (size_t i = 0; i < candidates.size(); ++i) {
    Eigen::Vector3d centre;
    const int64_t k = key(candidates[i], &centre);
    auto it = voxel.find(k);
    if (it == voxel.end()) {
      voxel.emplace(k, i);
    } else if ((candidates[i] - centre).squaredNorm() <
               (candidates[it->second] - centre).squaredNorm()) {
      it->second = i;
    }
  }
  std::vector<size_t> keep;
  keep.reserve(voxel.size());
  for (const auto& kv : voxel) keep.push_back(kv.second);
  std::sort(keep.begin(), keep.end());  // deterministic order
  const double stride = keep.size() > size_t(o.max_points) ? double(keep.size()) / o.max_points : 1;
  for (double f = 0; size_t(f) < keep.size(); f += stride) {
    out.points.push_back(candidates[keep[size_t(f)]]);
  }
  return out;
}

}  // namespace hm::calibrate
