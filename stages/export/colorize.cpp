#include "stages/export/colorize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"
#include "stages/export/surfaces.h"

namespace hm::exporter {
namespace {

// A point's neighbourhood for the surface estimate: three point spacings (point_radius_m is
// about half the spacing). There a point of a surface has some 30 neighbours, of an edge about
// 15, of a row of points (a cable, a rod, a corner) about 7, and a lone mixed-pixel return of
// the LiDAR (a range between a foreground edge and the background) none or one or two. The
// search stops at kNeighbourBound, enough for the support test and a PCA normal.
constexpr double kNeighbourhoodInRadii = 6;  // [point_radius_m]
constexpr int kNeighbourBound = 12;          // k of the nearest-neighbour search [points]
// Where the map is denser than point_radius_m assumes (a fine map: a few mm between points),
// a point's z-buffer disc is this many times its local spacing (surfaces.h), so that the splat
// cost follows the density: discs of one spacing cover a randomly sampled surface 63 %
// (1 − e⁻¹), of twice it 98 % (1 − e⁻⁴). On the 16-station demo fine map (29.5 M points) the
// 3 cm discs cost ~20 s per view.
constexpr float kDiscInSpacings = 2.0f;  // [spacing]
// min_occluder_neighbors (colorize.h): seen from a camera elsewhere, a mixed return hangs in
// mid-air in front of whatever lies behind it; as occluders they kept 7.6 % of a simulated
// room's ceiling uncoloured, 1.2 % without them (seen at grazing incidence, many ceiling points
// share one z-buffer cell). Such a point is still coloured.
// cos of the incidence below which an inclined surface's weight stops falling (a floor seen
// at 87° still beats no colour; weights must stay > 0).
constexpr float kMinWeightCos = 0.05f;
// blend_gate_dn (colorize.h): a sample that far from the best-resolved one shows something
// else there (a texture edge blurred differently by a coarser view, the foreground at a
// silhouette) rather than noise (σ ≈ 4–6 DN). On the simulated room (docs/export.md) the gate
// cuts poster misses from 33 % to 24 %.

// Bilinear sample at (u, v); the caller keeps (u, v) inside [0, rows-1] × [0, cols-1].
void Sample(const RgbImage& im, double u, double v, float* out) {
  const int u0 = std::min(static_cast<int>(u), im.rows - 2);
  const int v0 = std::min(static_cast<int>(v), im.cols - 2);
  const double fu = u - u0, fv = v - v0;
  const size_t stride = static_cast<size_t>(im.cols) * 3;
  const uint8_t* p = im.rgb.data() + static_cast<size_t>(u0) * stride + static_cast<size_t>(v0) * 3;
  for (int c = 0; c < 3; ++c) {
    const double top = (1 - fv) * p[c] + fv * p[3 + c];
    const double bottom = (1 - fv) * p[stride + c] + fv * p[stride + 3 + c];
    out[c] = static_cast<float>((1 - fu) * top + fu * bottom);
  }
}

}  // namespace

double RingResolution(const formats::RingIntrinsics& k, double theta) {
  RingCamera cam(k);
  const double radial = std::abs(cam.RadiusDerivative(theta));
  const double s = std::sin(theta);
  const double tangential = s > 1e-9 ? std::abs(cam.Radius(theta)) / s : radial;
  return std::min(radial, tangential);
}

bool CheckColorizeOptions(const ColorizeOptions& o, std::string* why) {
  if (!(o.max_range_m > o.min_range_m)) {
    *why = "max_range_m must exceed min_range_m";
    return false;
  }
  if (!(o.zbuffer_cell_px > 0) || !(o.point_radius_m > 0) || o.max_splat_cells < 0 ||
      o.blend_views < 1 || o.depth_tolerance_m < 0 ||
      !(o.max_incidence_deg >= 0 && o.max_incidence_deg < 89) || o.ring_margin_px < 0) {
    *why =
        "z-buffer cell, point radius and blend_views must be positive, tolerances >= 0, "
        "max_incidence_deg in [0, 89)";
    return false;
  }
  return true;
}

Colorizer::Colorizer(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& time,
                     const formats::Calibration& cal, const ColorizeOptions& o)
    : points_(points), time_(time), cal_(cal), o_(o) {
  std::string why;
  if (!CheckColorizeOptions(o, &why)) throw std::invalid_argument("colorize: " + why);
  if (cal.intrinsics.a.empty()) throw std::invalid_argument("colorize: no ring polynomial");
  if (time.size() != points.size()) {
    throw std::invalid_argument("colorize: one capture time per point is required");
  }
  grid_rows_ = static_cast<long>(std::ceil(cal.image.rows / o.zbuffer_cell_px));
  grid_cols_ = static_cast<long>(std::ceil(cal.image.cols / o.zbuffer_cell_px));
  const size_t nk = static_cast<size_t>(o.blend_views);
  best_w_.assign(points.size() * nk, 0.0f);
  best_rgb_.assign(points.size() * nk * 3, 0.0f);
  zbuf_.resize(static_cast<size_t>(grid_rows_ * grid_cols_));
  surfaces_ = EstimateSurfaces(points, kNeighbourhoodInRadii * o.point_radius_m, kNeighbourBound);
  for (uint8_t c : surfaces_.neighbours) isolated_ += c < o.min_occluder_neighbors;
  // Each point's disc: point_radius_m, or less where the local spacing says the map is denser.
  radius_.resize(points.size());
  const float r_max = static_cast<float>(o.point_radius_m);
  for (size_t i = 0; i < points.size(); ++i) {
    const float sp = surfaces_.spacing[i];
    radius_[i] = sp > 0 ? std::min(r_max, kDiscInSpacings * sp) : r_max;
  }
  surfaces_.spacing = {};  // radius_ holds what is needed
  // A point whose time is not finite passes every view's window test in AddView: then no view
  // may be skipped (HasPointsInWindow says true throughout).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double t : time) {
    if (!std::isfinite(t)) {
      any_time_ = true;
      continue;
    }
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  if (!any_time_ && lo <= hi) {
    time_t0_ = lo;
    // 1 s bins, at most 2^20 of them whatever the span.
    time_bin_s_ = std::max(1.0, (hi - lo) / double(1 << 20));
    const size_t bins = static_cast<size_t>((hi - lo) / time_bin_s_) + 1;
    time_cum_.assign(bins + 1, 0);
    for (double t : time) {
      const size_t b = std::min(bins - 1, static_cast<size_t>((t - time_t0_) / time_bin_s_));
      ++time_cum_[b + 1];
    }
    for (size_t b = 1; b <= bins; ++b) time_cum_[b] += time_cum_[b - 1];
  }
}

bool Colorizer::HasPointsInWindow(const ColorView& view) const {
  if (any_time_) return true;
  if (time_cum_.empty() || !(view.t_max >= view.t_min)) return false;
  const double bins = double(time_cum_.size() - 1);
  const double b0 = std::floor((view.t_min - time_t0_) / time_bin_s_);
  const double b1 = std::floor((view.t_max - time_t0_) / time_bin_s_);
  if (b1 < 0 || b0 >= bins) return false;
  const size_t first = static_cast<size_t>(std::max(0.0, b0));
  const size_t last = static_cast<size_t>(std::min(bins - 1, b1));
  return time_cum_[last + 1] > time_cum_[first];
}

size_t Colorizer::AddView(const ColorView& view, const RgbImage& image) {
  const formats::ImageGeometry& g = cal_.image;
  const formats::RingIntrinsics& k = cal_.intrinsics;
  if (image.rows != g.rows || image.cols != g.cols ||
      image.rgb.size() != static_cast<size_t>(g.rows) * g.cols * 3) {
    throw std::invalid_argument("colorize: image of " + std::to_string(image.rows) + "x" +
                                std::to_string(image.cols) + " px, the calibration's is " +
                                std::to_string(g.rows) + "x" + std::to_string(g.cols));
  }
  const double* poly = k.a.data();
  const int na = static_cast<int>(k.a.size());
  const size_t n = points_.size();
  const size_t nk = static_cast<size_t>(o_.blend_views);
  // Reused from view to view: a fresh 40 bytes per point each view was page faults (on 29.5 M
  // points, 1.2 GB per view).
  proj_.resize(n);
  std::vector<Projection>& proj = proj_;
  const Eigen::Matrix3d R = view.camera_from_map.linear();
  const Eigen::Vector3d t = view.camera_from_map.translation();
  // 1. Project every point in range (occluders come from the whole map, not the window).
#pragma omp parallel for schedule(static)
  for (long li = 0; li < static_cast<long>(n); ++li) {
    Projection& pr = proj[static_cast<size_t>(li)];
    pr.cell = -1;
    const Eigen::Vector3d p = R * points_[static_cast<size_t>(li)] + t;
    const double r = p.norm();
    if (r < o_.min_range_m || r > o_.max_range_m || !(r > 1e-12)) continue;
    // Π of eq. 2–5 (ProjectRing) with r(θ) and r'(θ) from one Horner pass and cos φ, sin φ,
    // sin θ as ratios: the transcendental calls of the generic projection (acos twice, atan2,
    // sincos, sin, hypot) were half of a view's time on the demo fine map.
    const double rxy = std::sqrt(p.x() * p.x() + p.y() * p.y());
    const double theta = std::acos(std::clamp(p.z() / r, -1.0, 1.0));
    double rad = poly[na - 1], drad = 0;
    for (int j = na - 2; j >= 0; --j) {
      drad = drad * theta + rad;
      rad = rad * theta + poly[j];
    }
    const double cphi = rxy > 0 ? p.x() / rxy : 1.0, sphi = rxy > 0 ? p.y() / rxy : 0.0;
    const double x = rad * cphi, y = rad * sphi;
    const Eigen::Vector2d uv(k.c * x + k.d * y + k.u0, k.e * x + y + k.v0);
    if (uv[0] < 0 || uv[1] < 0 || uv[0] > g.rows - 1 || uv[1] > g.cols - 1) continue;
    pr = Projection();
    const double radial = std::abs(drad);
    const double s = rxy / r;  // sin θ
    const double tangential = s > 1e-9 ? std::abs(rad) / s : radial;
    // The footprint of a disc of point_radius_m facing the camera: an ellipse in the image
    // whose axes follow the ring's radial and tangential resolution.
    const double ang = radius_[static_cast<size_t>(li)] / r;  // [rad]
    const double du0 = uv[0] - k.u0, dv0 = uv[1] - k.v0;
    const double rho = std::sqrt(du0 * du0 + dv0 * dv0);
    pr.cell = static_cast<long>(uv[0] / o_.zbuffer_cell_px) * grid_cols_ +
              static_cast<long>(uv[1] / o_.zbuffer_cell_px);
    pr.u = static_cast<float>(uv[0]);
    pr.v = static_cast<float>(uv[1]);
    pr.range = static_cast<float>(r);
    pr.res_min = static_cast<float>(std::min(radial, tangential));
    const Eigen::Vector3f& nm = surfaces_.normal[static_cast<size_t>(li)];
    if (nm.squaredNorm() > 0) {
      pr.cos_inc = static_cast<float>(std::abs((R * nm.cast<double>()).dot(p)) / r);
    }
    const double cap = o_.max_splat_cells;
    pr.splat_r = static_cast<float>(std::min(cap, ang * radial / o_.zbuffer_cell_px));
    pr.splat_t = static_cast<float>(std::min(cap, ang * tangential / o_.zbuffer_cell_px));
    if (rho > 1e-9) {
      pr.dir_u = static_cast<float>(du0 / rho);
      pr.dir_v = static_cast<float>(dv0 / rho);
    }
  }
  // 2. The z-buffer: nearest range per cell, each point splatted over its footprint (half a
  // cell of slack so that a footprint touching a cell covers it). Isolated points (mixed
  // returns, see min_occluder_neighbors) occlude nothing.
  // Each thread splats its share of the points into its own z-buffer, and the buffers merge by
  // a per-cell minimum: the result does not depend on the order. (One band of rows per thread
  // had every thread read every point's projection, 1.2 GB per view on 25 M points.)
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  zbufs_.resize(static_cast<size_t>(threads));
  const float inf = std::numeric_limits<float>::infinity();
  // Reset here, not in the team: a team smaller than asked for must not leave an old view's
  // depths in a buffer the merge reads.
  for (std::vector<float>& zb : zbufs_)
    zb.assign(static_cast<size_t>(grid_rows_ * grid_cols_), inf);
#pragma omp parallel num_threads(threads)
  {
    int tid = 0;
#ifdef _OPENMP
    tid = omp_get_thread_num();
#endif
    std::vector<float>& zb = zbufs_[static_cast<size_t>(tid)];
#pragma omp for schedule(static)
    for (long li = 0; li < static_cast<long>(n); ++li) {
      const size_t i = static_cast<size_t>(li);
      const Projection& pr = proj[i];
      if (pr.cell < 0 || surfaces_.neighbours[i] < o_.min_occluder_neighbors) continue;
      const long cu = pr.cell / grid_cols_, cv = pr.cell % grid_cols_;
      const float a = pr.splat_r + 0.5f, b = pr.splat_t + 0.5f;
      const long s = static_cast<long>(std::max(a, b));
      const float ia2 = 1.0f / (a * a), ib2 = 1.0f / (b * b);
      for (long du = std::max(-s, -cu); du <= s && cu + du < grid_rows_; ++du) {
        for (long dv = std::max(-s, -cv); dv <= s && cv + dv < grid_cols_; ++dv) {
          const float x = du * pr.dir_u + dv * pr.dir_v, y = dv * pr.dir_u - du * pr.dir_v;
          if (x * x * ia2 + y * y * ib2 > 1.0f) continue;
          float& z = zb[static_cast<size_t>((cu + du) * grid_cols_ + cv + dv)];
          z = std::min(z, pr.range);
        }
      }
    }
  }
  const long cells = grid_rows_ * grid_cols_;
#pragma omp parallel for schedule(static)
  for (long c = 0; c < cells; ++c) {
    float z = inf;
    for (const std::vector<float>& zb : zbufs_) z = std::min(z, zb[static_cast<size_t>(c)]);
    zbuf_[static_cast<size_t>(c)] = z;
  }
  // 3. Depth test and colour sample for the points of the view's time window.
  size_t hidden = 0, visible = 0;
  const double ring_lo = g.ring_min_px + o_.ring_margin_px;
  const double ring_hi = g.ring_max_px - o_.ring_margin_px;
  const double tan_incidence = std::tan(o_.max_incidence_deg * kDeg);
#pragma omp parallel for schedule(static) reduction(+ : hidden, visible)
  for (long li = 0; li < static_cast<long>(n); ++li) {
    const size_t i = static_cast<size_t>(li);
    const Projection& pr = proj[i];
    if (pr.cell < 0 || time_[i] < view.t_min || time_[i] > view.t_max) continue;
    const double du = pr.u - k.u0, dv = pr.v - k.v0;
    const double rho = std::sqrt(du * du + dv * dv);
    if (rho < ring_lo || rho > ring_hi) continue;
    // On a surface inclined by β to the view ray, range grows by R·δ·tan β over an angle δ;
    // δ = the point's own footprint plus one z-buffer cell, β up to max_incidence_deg.
    const double extent = radius_[i] + pr.range * o_.zbuffer_cell_px / pr.res_min;
    const double tol = o_.depth_tolerance_m + tan_incidence * extent;
    if (pr.range > zbuf_[static_cast<size_t>(pr.cell)] + tol) {
      ++hidden;
      continue;
    }
    ++visible;
    // Image pixels per metre of surface: the ring's resolution over the range, times cos β
    // where the surface is inclined by β (its footprint stretches by 1/cos β along the tilt).
    // Views facing the surface also move the sample least when the point lies off it (range
    // noise): a tilted view sees a neighbour of the point instead.
    const float w = pr.res_min / pr.range * std::max(kMinWeightCos, pr.cos_inc);
    float* bw = &best_w_[i * nk];
    float* bc = &best_rgb_[i * nk * 3];
    size_t slot = nk;
    while (slot > 0 && bw[slot - 1] < w) --slot;
    if (slot == nk) continue;
    for (size_t j = nk - 1; j > slot; --j) {
      bw[j] = bw[j - 1];
      std::copy(bc + 3 * (j - 1), bc + 3 * j, bc + 3 * j);
    }
    bw[slot] = w;
    Sample(image, pr.u, pr.v, bc + 3 * slot);
  }
  hidden_ += hidden;
  visible_ += visible;
  if (visible > 0) ++views_used_;
  return visible;
}

ColorizeResult Colorizer::Finish() const {
  const size_t n = points_.size();
  const size_t nk = static_cast<size_t>(o_.blend_views);
  ColorizeResult res;
  res.hidden_samples = hidden_;
  res.visible_samples = visible_;
  res.views_used = views_used_;
  res.isolated_points = isolated_;
  res.rgb.assign(n * 3, 0);
  res.colored.assign(n, 0);
  res.views.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    double sw = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int used = 0;
    const float* best = &best_rgb_[i * nk * 3];
    for (size_t j = 0; j < nk; ++j) {
      const float w = best_w_[i * nk + j];
      if (w <= 0) break;
      const float* sample = &best_rgb_[(i * nk + j) * 3];
      if (std::max({std::abs(sample[0] - best[0]), std::abs(sample[1] - best[1]),
                    std::abs(sample[2] - best[2])}) > float(o_.blend_gate_dn)) {
        continue;
      }
      ++used;
      sw += w;
      for (int ch = 0; ch < 3; ++ch) c[ch] += w * best_rgb_[(i * nk + j) * 3 + ch];
    }
    if (used == 0) continue;
    for (int ch = 0; ch < 3; ++ch) {
      res.rgb[i * 3 + ch] = static_cast<uint8_t>(std::clamp(std::lround(c[ch] / sw), 0L, 255L));
    }
    res.colored[i] = 1;
    res.views[i] = static_cast<uint8_t>(used);
    ++res.colored_count;
  }
  return res;
}

}  // namespace hm::exporter
