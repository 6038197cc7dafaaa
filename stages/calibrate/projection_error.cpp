// Projection error, eq. (10): the mean Euclidean distance [px] from each projected LiDAR edge
// point to the nearest camera edge pixel, the largest 10 % dropped. (The seed's code averaged
// squared distances; this is the paper's definition, docs/calibration-format.md.)
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "stages/calibrate/core.h"
#include "stages/common/camera_model.h"

namespace hm::calibrate {

EdgeDistance BuildEdgeDistance(const Image8& edges) {
  return BuildEdgeDistance(EdgeSetFromImage(edges));
}

EdgeDistance BuildEdgeDistance(const EdgeSet& set) {
  // Rasterize the edge points (the last point of a pixel keeps it).
  Image8 edges;
  edges.rows = set.rows;
  edges.cols = set.cols;
  edges.data.assign(size_t(set.rows) * set.cols, 0);
  std::vector<int> point_of_pixel(edges.data.size(), -1);
  for (size_t i = 0; i < set.q.size(); ++i) {
    const int u = std::clamp(int(std::lround(set.q[i][0])), 0, set.rows - 1);
    const int v = std::clamp(int(std::lround(set.q[i][1])), 0, set.cols - 1);
    edges.data[size_t(u) * set.cols + v] = 255;
    point_of_pixel[size_t(u) * set.cols + v] = int(i);
  }
  EdgeDistance d;
  d.q = set.q;
  d.rows = edges.rows;
  d.cols = edges.cols;
  d.nearest.assign(size_t(d.rows) * d.cols, -1);
  cv::Mat src(edges.rows, edges.cols, CV_8U);
  bool any = false;
  for (size_t k = 0; k < edges.data.size(); ++k) {
    src.data[k] = edges.data[k] ? 0 : 255;  // distances are to the zero pixels
    any = any || edges.data[k];
  }
  if (!any) return d;
  cv::Mat dist, labels;
  cv::distanceTransform(src, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Each edge pixel carries its own label; map labels back to pixel indices.
  std::vector<int> pixel_of_label(size_t(edges.rows) * edges.cols + 1, -1);
  for (int u = 0; u < edges.rows; ++u) {
    for (int v = 0; v < edges.cols; ++v) {
      if (src.at<uint8_t>(u, v) == 0) {
        pixel_of_label[size_t(labels.at<int>(u, v))] = point_of_pixel[size_t(u) * edges.cols + v];
      }
    }
  }
  for (int u = 0; u < edges.rows; ++u) {
    for (int v = 0; v < edges.cols; ++v) {
      d.nearest[size_t(u) * d.cols + v] = pixel_of_label[size_t(labels.at<int>(u, v))];
    }
  }
  return d;
}

std::vector<double> EdgeDistances(const EdgeDistance& dist, const std::vector<Eigen::Vector3d>& p,
                                  const formats::Calibration& cal) {
  const RingCamera cam(cal.intrinsics);
  std::vector<double> e;
  e.reserve(p.size());
  for (const auto& pt : p) {
    Eigen::Vector2d uv;
    if (!cam.Project(cal.camera_from_lidar * pt, &uv) || !InRing(cal.image, cal.intrinsics, uv)) {
      continue;
    }
    // The labelled nearest edge pixel of the four pixels around the point; the exact distance
    // from the sub-pixel point to each, the smallest kept.
    double best = INFINITY;
    const int u0 = int(std::floor(uv[0])), v0 = int(std::floor(uv[1]));
    for (int du = 0; du <= 1; ++du) {
      for (int dv = 0; dv <= 1; ++dv) {
        const int u = std::clamp(u0 + du, 0, dist.rows - 1),
                  v = std::clamp(v0 + dv, 0, dist.cols - 1);
        const int k = dist.nearest[size_t(u) * dist.cols + v];
        if (k < 0) continue;
        best = std::min(best, (uv - dist.q[size_t(k)]).norm());
      }
    }
    if (std::isfinite(best)) e.push_back(best);
  }
  return e;
}

double TrimmedMean(std::vector<double> e, double trim, int* used) {
  *used = int(e.size());
  if (e.empty()) return NAN;
  std::sort(e.begin(), e.end());
  const size_t keep = std::max<size_t>(1, size_t(std::floor(e.size() * (1.0 - trim))));
  double sum = 0;
  for (size_t i = 0; i < keep; ++i) sum += e[i];
  *used = int(keep);
  return sum / double(keep);
}

double ProjectionError(const EdgeDistance& dist, const std::vector<Eigen::Vector3d>& p,
                       const formats::Calibration& cal, double trim, int* used) {
  return TrimmedMean(EdgeDistances(dist, p, cal), trim, used);
}

}  // namespace hm::calibrate
