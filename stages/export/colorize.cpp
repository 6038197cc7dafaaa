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
#include "stages/export/colorize_view.h"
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
// The map's blocks (colorize_blocks.h): a view tests a block's bounding sphere against its range
// and polar band before touching its points. Half a metre keeps a block's points few enough
// (hundreds on a fine map) that a sphere half outside the range or the ring costs little.
constexpr double kBlockEdgeM = 0.5;  // [m]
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
  zbuf_.resize(static_cast<size_t>(grid_rows_ * grid_cols_));
  theta_mask_ = std::make_unique<ThetaMask>(cal.image, cal.intrinsics,
                                            cal.image.ring_min_px + o.ring_margin_px,
                                            cal.image.ring_max_px - o.ring_margin_px);
  {
    PointSurfaces surfaces =
        EstimateSurfaces(points, kNeighbourhoodInRadii * o.point_radius_m, kNeighbourBound);
    for (uint8_t c : surfaces.neighbours) isolated_ += c < o.min_occluder_neighbors;
    blocks_ = MakeBlocks(points, time, kBlockEdgeM);
    // Each point's disc: point_radius_m, or less where the local spacing says the map is
    // denser. The per-point arrays follow the blocks' order: a view reads them in sequence.
    const size_t m = blocks_.order.size();
    radius_.resize(m);
    normal_.resize(m);
    occluder_.resize(m);
    const float r_max = static_cast<float>(o.point_radius_m);
    for (size_t j = 0; j < m; ++j) {
      const size_t i = blocks_.order[j];
      const float sp = surfaces.spacing[i];
      radius_[j] = sp > 0 ? std::min(r_max, kDiscInSpacings * sp) : r_max;
      normal_[j] = surfaces.normal[i];
      occluder_[j] = surfaces.neighbours[i] >= o.min_occluder_neighbors;
    }
  }
  const size_t nk = static_cast<size_t>(o.blend_views);
  best_w_.assign(blocks_.order.size() * nk, 0.0f);
  best_rgb_.assign(blocks_.order.size() * nk * 3, 0.0f);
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
  const size_t nk = static_cast<size_t>(o_.blend_views);
  const ViewGeometry vg{&g, &k, &o_, grid_cols_};
  const Eigen::Matrix3d R = view.camera_from_map.linear();
  const Eigen::Vector3d t = view.camera_from_map.translation();
  const std::vector<PointBlocks::Block>& blocks = blocks_.blocks;
  const long nb = static_cast<long>(blocks.size());
  const auto in_image = [&](double lo, double hi) { return theta_mask_->MayBeInImage(lo, hi); };
  const auto in_ring = [&](double lo, double hi) { return theta_mask_->MayBeInRing(lo, hi); };
  // 1. The z-buffer: nearest range per cell, each point in range splatted over its footprint
  // (half a cell of slack so that a footprint touching a cell covers it). Occluders come from
  // the whole map, not the window; isolated points (mixed returns, see min_occluder_neighbors)
  // occlude nothing. Each thread splats its blocks into its own z-buffer, and the buffers merge
  // by a per-cell minimum: the result does not depend on the order. Projections are computed
  // again in step 2 rather than kept: 40 bytes per point and view were most of the memory and
  // of the memory traffic.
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
#pragma omp for schedule(dynamic, 16)
    for (long bi = 0; bi < nb; ++bi) {
      const PointBlocks::Block& blk = blocks[static_cast<size_t>(bi)];
      const Eigen::Vector3d c = R * blk.centre + t;
      if (!MaySee(blk, c, o_, in_image)) continue;
      for (uint32_t j = blk.begin; j < blk.end; ++j) {
        if (!occluder_[j]) continue;
        Projection pr;
        const Eigen::Vector3d p = c + R * blocks_.offset[j].cast<double>();
        if (!ProjectPoint(vg, p, radius_[j], &pr)) continue;
        const long cu = pr.cell / grid_cols_, cv = pr.cell % grid_cols_;
        const float a = pr.splat_r + 0.5f, b = pr.splat_t + 0.5f;
        const long s = static_cast<long>(std::max(a, b));
        const float ia2 = 1.0f / (a * a), ib2 = 1.0f / (b * b);
        for (long du = std::max(-s, -cu); du <= s && cu + du < grid_rows_; ++du) {
          float* row = &zb[static_cast<size_t>((cu + du) * grid_cols_ + cv)];
          for (long dv = std::max(-s, -cv); dv <= s && cv + dv < grid_cols_; ++dv) {
            const float x = du * pr.dir_u + dv * pr.dir_v, y = dv * pr.dir_u - du * pr.dir_v;
            if (x * x * ia2 + y * y * ib2 > 1.0f) continue;
            row[dv] = std::min(row[dv], pr.range);
          }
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
  // 2. Depth test and colour sample for the points of the view's time window.
  size_t hidden = 0, visible = 0;
  const double ring_lo = g.ring_min_px + o_.ring_margin_px;
  const double ring_hi = g.ring_max_px - o_.ring_margin_px;
  const double tan_incidence = std::tan(o_.max_incidence_deg * kDeg);
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : hidden, visible)
  for (long bi = 0; bi < nb; ++bi) {
    const PointBlocks::Block& blk = blocks[static_cast<size_t>(bi)];
    // A block whose times all lie in the window needs no test per point; one whose finite
    // times all lie outside it has no point in it (a point of time NaN passes, as below).
    const bool all_in = blk.all_times_finite && blk.t_min >= view.t_min && blk.t_max <= view.t_max;
    if (blk.all_times_finite && (blk.t_max < view.t_min || blk.t_min > view.t_max)) continue;
    const Eigen::Vector3d c = R * blk.centre + t;
    if (!MaySee(blk, c, o_, in_ring)) continue;
    for (uint32_t j = blk.begin; j < blk.end; ++j) {
      if (!all_in) {
        const double ti = time_[blocks_.order[j]];
        if (ti < view.t_min || ti > view.t_max) continue;
      }
      Projection pr;
      const Eigen::Vector3d p = c + R * blocks_.offset[j].cast<double>();
      if (!ProjectPoint(vg, p, radius_[j], &pr)) continue;
      const double du = pr.u - k.u0, dv = pr.v - k.v0;
      const double rho = std::sqrt(du * du + dv * dv);
      if (rho < ring_lo || rho > ring_hi) continue;
      // On a surface inclined by β to the view ray, range grows by R·δ·tan β over an angle δ;
      // δ = the point's own footprint plus one z-buffer cell, β up to max_incidence_deg.
      const double extent = radius_[j] + pr.range * o_.zbuffer_cell_px / pr.res_min;
      const double tol = o_.depth_tolerance_m + tan_incidence * extent;
      if (pr.range > zbuf_[static_cast<size_t>(pr.cell)] + tol) {
        ++hidden;
        continue;
      }
      ++visible;
      // Image pixels per metre of surface: the ring's resolution over the range, times cos β
      // where the surface is inclined by β (its footprint stretches by 1/cos β along the
      // tilt). Views facing the surface also move the sample least when the point lies off it
      // (range noise): a tilted view sees a neighbour of the point instead.
      float cos_inc = 1;  // no normal
      const Eigen::Vector3f& nm = normal_[j];
      if (nm.squaredNorm() > 0) {
        cos_inc = static_cast<float>(std::abs((R * nm.cast<double>()).dot(p)) / p.norm());
      }
      const float w = pr.res_min / pr.range * std::max(kMinWeightCos, cos_inc);
      float* bw = &best_w_[j * nk];
      float* bc = &best_rgb_[j * nk * 3];
      size_t slot = nk;
      while (slot > 0 && bw[slot - 1] < w) --slot;
      if (slot == nk) continue;
      for (size_t q = nk - 1; q > slot; --q) {
        bw[q] = bw[q - 1];
        std::copy(bc + 3 * (q - 1), bc + 3 * q, bc + 3 * q);
      }
      bw[slot] = w;
      Sample(image, pr.u, pr.v, bc + 3 * slot);
    }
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
  for (size_t j = 0; j < blocks_.order.size(); ++j) {
    const size_t i = blocks_.order[j];
    double sw = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int used = 0;
    const float* best = &best_rgb_[j * nk * 3];
    for (size_t q = 0; q < nk; ++q) {
      const float w = best_w_[j * nk + q];
      if (w <= 0) break;
      const float* sample = &best_rgb_[(j * nk + q) * 3];
      if (std::max({std::abs(sample[0] - best[0]), std::abs(sample[1] - best[1]),
                    std::abs(sample[2] - best[2])}) > float(o_.blend_gate_dn)) {
        continue;
      }
      ++used;
      sw += w;
      for (int ch = 0; ch < 3; ++ch) c[ch] += w * sample[ch];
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
