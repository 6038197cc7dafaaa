// Camera edges Q (section III-A): Canny on the fused grey image inside the ring mask, with
// thresholds fixed or from the image's own gradient statistics (fusion: fusion.cpp).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "stages/calibrate/core.h"

namespace hm::calibrate {
namespace {

cv::Mat AsMat(const Image8& im) {
  return cv::Mat(im.rows, im.cols, im.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<uint8_t*>(im.data.data()));
}

Image8 FromMat(const cv::Mat& m) {
  Image8 out;
  out.rows = m.rows;
  out.cols = m.cols;
  out.channels = m.channels();
  cv::Mat c = m.isContinuous() ? m : m.clone();
  out.data.assign(c.data, c.data + size_t(c.rows) * c.cols * c.channels());
  return out;
}

cv::Mat GreyOf(const Image8& fused, double blur_px) {
  cv::Mat grey;
  if (fused.channels == 3) {
    cv::cvtColor(AsMat(fused), grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = AsMat(fused).clone();
  }
  if (blur_px > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), blur_px);
  return grey;
}

// Inside the ring, `margin` px from its borders, about the initial centre.
bool InRingMargin(int u, int v, const formats::ImageGeometry& g, const formats::RingIntrinsics& k,
                  double margin) {
  const double r = std::hypot(u - k.u0, v - k.v0);
  return r >= g.ring_min_px + margin && r <= g.ring_max_px - margin;
}

}  // namespace

CannyThresholds GradientThresholds(const Image8& fused, const formats::ImageGeometry& g,
                                   const formats::RingIntrinsics& k, const CameraEdgeOptions& o) {
  CannyThresholds t;
  if (o.thresholds != "gradient") {
    t.low = o.canny_low;
    t.high = o.canny_high;
    return t;
  }
  // The magnitude Canny thresholds: L2 norm of the 3×3 Sobel derivatives of its input.
  const cv::Mat grey = GreyOf(fused, o.blur_px);
  cv::Mat gu, gv, mag;
  cv::Sobel(grey, gu, CV_32F, 0, 1, 3);
  cv::Sobel(grey, gv, CV_32F, 1, 0, 3);
  cv::magnitude(gu, gv, mag);
  std::vector<float> m;
  for (int u = 1; u + 1 < mag.rows; ++u) {
    for (int v = 1; v + 1 < mag.cols; ++v) {
      if (InRingMargin(u, v, g, k, o.ring_margin_px)) m.push_back(mag.at<float>(u, v));
    }
  }
  t.from_gradient = true;
  if (m.empty()) return t;  // no ring: the caller fails on too few edges
  auto quantile = [&](double q) {
    const size_t i = std::min(m.size() - 1, size_t(q * double(m.size())));
    std::nth_element(m.begin(), m.begin() + long(i), m.end());
    return double(m[i]);
  };
  t.median = quantile(0.5);
  t.high = std::max(o.high_per_median * t.median, o.high_min);
  t.low = o.low_ratio * t.high;
  return t;
}

Image8 CameraEdges(const Image8& fused, const formats::ImageGeometry& g,
                   const formats::RingIntrinsics& k, const CameraEdgeOptions& o,
                   CannyThresholds* used) {
  const CannyThresholds t = GradientThresholds(fused, g, k, o);
  if (used) *used = t;
  const cv::Mat grey = GreyOf(fused, o.blur_px);
  cv::Mat edges;
  cv::Canny(grey, edges, t.low, t.high, 3, /*L2gradient=*/true);
  // The ring's border is a strong artificial edge (black outside); keep a margin inside it
  // wide enough for the uncertainty of the initial centre.
  for (int u = 0; u < edges.rows; ++u) {
    uint8_t* row = edges.ptr<uint8_t>(u);
    for (int v = 0; v < edges.cols; ++v) {
      if (!InRingMargin(u, v, g, k, o.ring_margin_px)) row[v] = 0;
    }
  }
  return FromMat(edges);
}

EdgeSet EdgeSetFromImage(const Image8& edges) {
  return EdgeSet{edges.rows, edges.cols, EdgePixels(edges), {}};
}

EdgeSet SubpixelEdges(const Image8& fused, const Image8& edges, double blur_px) {
  cv::Mat grey, gx, gy, mag;
  if (fused.channels == 3) {
    cv::cvtColor(AsMat(fused), grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = AsMat(fused).clone();
  }
  grey.convertTo(grey, CV_32F);
  if (blur_px > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), blur_px);
  cv::Sobel(grey, gx, CV_32F, 0, 1, 3);  // d/du (rows)
  cv::Sobel(grey, gy, CV_32F, 1, 0, 3);  // d/dv (columns)
  cv::magnitude(gx, gy, mag);
  auto at = [&](double u, double v) {  // bilinear, clamped
    u = std::clamp(u, 0.0, double(mag.rows - 1.001));
    v = std::clamp(v, 0.0, double(mag.cols - 1.001));
    const int u0 = int(u), v0 = int(v);
    const double fu = u - u0, fv = v - v0;
    return (1 - fu) * ((1 - fv) * mag.at<float>(u0, v0) + fv * mag.at<float>(u0, v0 + 1)) +
           fu * ((1 - fv) * mag.at<float>(u0 + 1, v0) + fv * mag.at<float>(u0 + 1, v0 + 1));
  };
  EdgeSet out{edges.rows, edges.cols, {}, {}};
  for (int u = 0; u < edges.rows; ++u) {
    for (int v = 0; v < edges.cols; ++v) {
      if (!edges.data[size_t(u) * edges.cols + v]) continue;
      Eigen::Vector2d n(gx.at<float>(u, v), gy.at<float>(u, v));
      Eigen::Vector2d p(u, v);
      if (n.norm() > 1e-6) {
        n.normalize();
        const double m0 = mag.at<float>(u, v), mm = at(u - n[0], v - n[1]),
                     mp = at(u + n[0], v + n[1]);
        const double den = mm - 2 * m0 + mp;
        if (den < 0) p += std::clamp(0.5 * (mm - mp) / den, -0.5, 0.5) * n;
      }
      out.q.push_back(p);
    }
  }
  return out;
}

void AddEdgeNormals(const Image8& fused, double blur_px, EdgeSet* set) {
  cv::Mat grey, gu, gv;
  if (fused.channels == 3) {
    cv::cvtColor(AsMat(fused), grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = AsMat(fused).clone();
  }
  grey.convertTo(grey, CV_32F);
  if (blur_px > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), blur_px);
  cv::Sobel(grey, gu, CV_32F, 0, 1, 3);
  cv::Sobel(grey, gv, CV_32F, 1, 0, 3);
  set->n.clear();
  for (const auto& q : set->q) {
    const int u = std::clamp(int(std::lround(q[0])), 0, gu.rows - 1);
    const int v = std::clamp(int(std::lround(q[1])), 0, gu.cols - 1);
    Eigen::Vector2d g(gu.at<float>(u, v), gv.at<float>(u, v));
    set->n.push_back(g.norm() > 1e-9 ? Eigen::Vector2d(g.normalized()) : Eigen::Vector2d::Zero());
  }
}

std::vector<Eigen::Vector2d> EdgePixels(const Image8& edges) {
  std::vector<Eigen::Vector2d> q;
  for (int u = 0; u < edges.rows; ++u) {
    for (int v = 0; v < edges.cols; ++v) {
      if (edges.data[size_t(u) * edges.cols + v]) q.emplace_back(u, v);
    }
  }
  return q;
}

}  // namespace hm::calibrate
