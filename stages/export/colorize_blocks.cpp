#include "stages/export/colorize_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace hm::exporter {

PointBlocks MakeBlocks(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& time,
                       double edge_m) {
  if (points.size() >= std::numeric_limits<uint32_t>::max()) {
    throw std::invalid_argument("colorize: more than 2^32 - 1 points");
  }
  if (time.size() != points.size()) throw std::invalid_argument("colorize: one time per point");
  PointBlocks out;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!(lo.x() <= hi.x())) return out;  // no finite point
  // 21 bits per axis in the key.
  const double edge = std::max(edge_m, (hi - lo).maxCoeff() / double(1 << 20));
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!p.allFinite()) continue;
    uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const auto c = static_cast<uint64_t>(std::min(double((1 << 21) - 1), (p[a] - lo[a]) / edge));
      key = (key << 21) | c;
    }
    keyed.emplace_back(key, static_cast<uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  out.order.resize(keyed.size());
  out.offset.resize(keyed.size());
  for (size_t j = 0; j < keyed.size();) {
    size_t e = j;
    while (e < keyed.size() && keyed[e].first == keyed[j].first) ++e;
    PointBlocks::Block b;
    b.begin = static_cast<uint32_t>(j);
    b.end = static_cast<uint32_t>(e);
    Eigen::Vector3d bl = points[keyed[j].second], bh = bl;
    b.t_min = std::numeric_limits<double>::infinity();
    b.t_max = -b.t_min;
    for (size_t q = j; q < e; ++q) {
      const uint32_t i = keyed[q].second;
      bl = bl.cwiseMin(points[i]);
      bh = bh.cwiseMax(points[i]);
      const double t = time[i];
      if (!std::isfinite(t)) {
        b.all_times_finite = false;
        continue;
      }
      b.t_min = std::min(b.t_min, t);
      b.t_max = std::max(b.t_max, t);
    }
    b.centre = 0.5 * (bl + bh);
    double r2 = 0;
    for (size_t q = j; q < e; ++q) {
      const uint32_t i = keyed[q].second;
      out.order[q] = i;
      out.offset[q] = (points[i] - b.centre).cast<float>();
      r2 = std::max(r2, (points[i] - b.centre).squaredNorm());
    }
    // The float offsets move a point by ~1e-7 of the block's size; the slack covers it.
    b.radius = std::sqrt(r2) * (1 + 1e-6) + 1e-9;
    out.blocks.push_back(b);
    j = e;
  }
  return out;
}

ThetaMask::ThetaMask(const formats::ImageGeometry& g, const formats::RingIntrinsics& k,
                     double ring_lo, double ring_hi) {
  std::vector<int> image(kBins, 0), ring(kBins, 0);
  const int na = static_cast<int>(k.a.size());
  constexpr int kAzimuths = 7200;  // 0.05° steps
  constexpr int kPerBin = 4;       // θ samples per bin, its edges included
  std::vector<double> cos_phi(kAzimuths), sin_phi(kAzimuths);
  for (int a = 0; a < kAzimuths; ++a) {
    cos_phi[static_cast<size_t>(a)] = std::cos(2 * M_PI * a / kAzimuths);
    sin_phi[static_cast<size_t>(a)] = std::sin(2 * M_PI * a / kAzimuths);
  }
  for (int b = 0; b < kBins; ++b) {
    for (int s = 0; s <= kPerBin && !(image[b] && ring[b]); ++s) {
      const double theta = M_PI * (b + double(s) / kPerBin) / kBins;
      double rad = k.a[na - 1];
      for (int j = na - 2; j >= 0; --j) rad = rad * theta + k.a[j];
      for (int a = 0; a < kAzimuths; ++a) {
        const double x = rad * cos_phi[static_cast<size_t>(a)];
        const double y = rad * sin_phi[static_cast<size_t>(a)];
        const double u = k.c * x + k.d * y + k.u0, v = k.e * x + y + k.v0;
        if (u < 0 || v < 0 || u > g.rows - 1 || v > g.cols - 1) continue;
        image[b] = 1;
        const double rho = std::hypot(u - k.u0, v - k.v0);
        if (rho >= ring_lo && rho <= ring_hi) {
          ring[b] = 1;
          break;
        }
      }
    }
  }
  in_image_.assign(kBins + 1, 0);
  in_ring_.assign(kBins + 1, 0);
  for (int b = 0; b < kBins; ++b) {
    in_image_[b + 1] = in_image_[b] + image[b];
    in_ring_[b + 1] = in_ring_[b] + ring[b];
  }
}

bool ThetaMask::Any(const std::vector<int>& cum, double lo, double hi) const {
  if (!(lo <= hi)) return true;  // NaN: no claim
  const double scale = kBins / M_PI;
  const int b0 = std::max(0, static_cast<int>(std::floor(lo * scale)) - 2);
  const int b1 = std::min(kBins - 1, static_cast<int>(std::floor(hi * scale)) + 2);
  if (b1 < b0) return false;
  return cum[static_cast<size_t>(b1 + 1)] > cum[static_cast<size_t>(b0)];
}

}  // namespace hm::exporter
