// Fine-map denoising (denoise.h): per voxel a robust fit of up to two planes to the returns
// around the voxel's centroid, then every return projected onto the nearest plane it belongs to.
#include "stages/fine/denoise.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "stages/common/kdtree.h"

namespace hm::fine {

bool CheckDenoise(const DenoiseOptions& o, std::string* why) {
  if (o.min_radius_m > o.max_radius_m) {
    *why = "denoise_min_radius_m must not exceed denoise_max_radius_m";
    return false;
  }
  if (o.min_points < 3 || o.max_fit_points < o.min_points) {
    *why = "denoise_min_points must be >= 3 and <= denoise_max_fit_points";
    return false;
  }
  return true;
}

namespace {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit normal, towards the scans that saw it
  Eigen::Vector3d c = Eigen::Vector3d::Zero();   // a point on it (its inliers' mean) [m]
  int inliers = 0;
};

struct VoxelFit {
  Plane plane[2];
  int planes = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the voxel's centroid [m]
  double radius = 0;                                 // tangential reach of the fit [m]
  int edge = 0;  // two planes meeting at an edge: +1 convex, -1 concave, 0 none (ClassifyEdge)
  Eigen::Vector3d line_point = Eigen::Vector3d::Zero(), line_dir = Eigen::Vector3d::UnitZ();
};

// Two planes closer to parallel than asin(this) (20°) are two faces of a slab, not an edge.
constexpr double kMinEdgeSin = 0.34;
constexpr double kLayerCos = 0.94;  // cos 20°

uint64_t VoxelKey(const Eigen::Vector3d& p, double voxel) {
  const auto cell = [&](double x) {
    return static_cast<uint64_t>(static_cast<int64_t>(std::floor(x / voxel)) + (1 << 20)) &
           0x1FFFFF;
  };
  return cell(p.x()) << 42 | cell(p.y()) << 21 | cell(p.z());
}

// splitmix64: a small reproducible generator seeded per voxel, so the result does not depend
// on the thread that fits a voxel.
uint64_t Next(uint64_t* s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// One fit's neighbourhood: positions, their σ and whether each was seen from the front of a
// plane is decided per point by its origin.
struct Pool {
  std::vector<Eigen::Vector3d> p, view;  // point, direction to its scan origin (unit)
};

// Best plane by RANSAC over pool points not yet taken, scored by a Gaussian kernel of σ on
// the distances of the points within `band` of it (and within `radius` of `centre` along
// it): a plane through one face's returns scores above a bevel across an edge that holds as
// many returns but spread over the band. False when the best has fewer than min_points.
bool Ransac(const Pool& pool, const std::vector<char>& taken, const Eigen::Vector3d& centre,
            double radius, double sigma, double band, const DenoiseOptions& o, uint64_t* rng,
            Plane* out) {
  std::vector<int> free;
  for (size_t i = 0; i < pool.p.size(); ++i) {
    if (!taken[i]) free.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(free.size()) < o.min_points) return false;
  double best = 0;
  const double k = -0.5 / (sigma * sigma);
  for (int t = 0; t < o.ransac_trials; ++t) {
    const Eigen::Vector3d& a = pool.p[free[Next(rng) % free.size()]];
    const Eigen::Vector3d& b = pool.p[free[Next(rng) % free.size()]];
    const Eigen::Vector3d& c = pool.p[free[Next(rng) % free.size()]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-3 * (b - a).squaredNorm() + 1e-12) continue;
    n.normalize();
    int count = 0;
    double score = 0;
    for (int i : free) {
      const double d = n.dot(pool.p[i] - a);
      if (std::abs(d) > band) continue;
      const Eigen::Vector3d r = pool.p[i] - centre;
      const double dn = n.dot(r);
      if (r.squaredNorm() - dn * dn > radius * radius) continue;
      ++count;
      score += std::exp(k * d * d);
    }
    if (count >= o.min_points && score > best) {
      best = score;
      out->n = n;
      out->c = a;
      out->inliers = count;
    }
  }
  return best > 0;
}

// Two planes that meet at an edge: the surface is the boundary of the solid behind both
// (convex: each plane's points lie behind the other) or behind either (concave: in front).
// Classified from the planes' centroids; parallel pairs (a slab) and unclear ones are none.
void ClassifyEdge(VoxelFit* f) {
  if (f->planes < 2) return;
  const Plane& a = f->plane[0];
  const Plane& b = f->plane[1];
  const Eigen::Vector3d u = a.n.cross(b.n);
  if (u.norm() < kMinEdgeSin) return;
  const double ab = a.n.dot(b.c - a.c), ba = b.n.dot(a.c - b.c);
  if (ab < 0 && ba < 0) f->edge = 1;
  if (ab > 0 && ba > 0) f->edge = -1;
  if (f->edge == 0) return;
  f->line_dir = u.normalized();
  Eigen::Matrix3d m;
  m << a.n.transpose(), b.n.transpose(), f->line_dir.transpose();
  f->line_point =
      m.inverse() * Eigen::Vector3d(a.n.dot(a.c), b.n.dot(b.c), f->line_dir.dot(f->centre));
}

// Two planes facing the same way, nearly parallel and closer than two bands: one surface's
// noise split into two layers (each half a Gaussian), not two surfaces.
bool Layered(const Plane& a, const Plane& b, double band) {
  return a.n.dot(b.n) > kLayerCos && std::abs(a.n.dot(b.c - a.c)) < 2 * band;
}

// Up to two planes for the voxel centred at `centre`; a plane is kept when its inliers' RMS
// distance is that of one surface under the noise model.
VoxelFit FitVoxel(const Pool& pool, const Eigen::Vector3d& centre, double sigma, double radius,
                  const DenoiseOptions& o, uint64_t seed) {
  VoxelFit fit;
  fit.centre = centre;
  fit.radius = radius;
  const double band = o.inlier_sigmas * sigma;
  uint64_t rng = seed;
  std::vector<char> taken(pool.p.size(), 0);
  Plane hyp[2];
  int n = 0;
  for (; n < 2; ++n) {
    if (!Ransac(pool, taken, centre, radius, sigma, band, o, &rng, &hyp[n])) break;
    for (size_t i = 0; i < pool.p.size(); ++i) {
      if (std::abs(hyp[n].n.dot(pool.p[i] - hyp[n].c)) <= band) taken[i] = 1;
    }
  }
  // Orient each hypothesis towards the scans that saw its points (most of them).
  for (int k = 0; k < n; ++k) {
    double s = 0;
    for (size_t i = 0; i < pool.p.size(); ++i) {
      if (std::abs(hyp[k].n.dot(pool.p[i] - hyp[k].c)) <= band) s += hyp[k].n.dot(pool.view[i]);
    }
    if (s < 0) hyp[k].n = -hyp[k].n;
  }
  if (n == 2 && Layered(hyp[0], hyp[1], band)) n = 1;
  // Assign every point to the nearer plane it faces, refit each by PCA of its own points.
  std::vector<double> rms(2, 0.0);
  for (int iter = 0; iter < 3 && n > 0; ++iter) {
    Eigen::Vector3d sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    Eigen::Matrix3d sq[2] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
    int cnt[2] = {0, 0};
    double res2[2] = {0, 0};
    for (size_t i = 0; i < pool.p.size(); ++i) {
      int best = -1;
      double best_d = band;
      for (int k = 0; k < n; ++k) {
        if (hyp[k].n.dot(pool.view[i]) <= 0) continue;  // seen from behind this plane
        const double d = std::abs(hyp[k].n.dot(pool.p[i] - hyp[k].c));
        const Eigen::Vector3d r = pool.p[i] - centre;
        const double dn = hyp[k].n.dot(r);
        if (d <= best_d && r.squaredNorm() - dn * dn <= radius * radius) {
          best = k;
          best_d = d;
        }
      }
      if (best < 0) continue;
      const Eigen::Vector3d q = pool.p[i] - centre;  // centred: no cancellation in the sums
      sum[best] += q;
      sq[best] += q * q.transpose();
      res2[best] += best_d * best_d;
      ++cnt[best];
    }
    int kept = 0;
    for (int k = 0; k < n; ++k) {
      if (cnt[k] < o.min_points) continue;
      const Eigen::Vector3d mean = sum[k] / cnt[k];
      const Eigen::Matrix3d cov = sq[k] / cnt[k] - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      Eigen::Vector3d nk = es.eigenvectors().col(0);
      if (nk.dot(hyp[k].n) < 0) nk = -nk;
      Plane p;
      p.n = nk;
      p.c = centre + mean;
      p.inliers = cnt[k];
      rms[static_cast<size_t>(kept)] = std::sqrt(res2[k] / cnt[k]);
      hyp[kept++] = p;
    }
    n = kept;
    if (n == 2 && Layered(hyp[0], hyp[1], band)) {
      n = 1;
      iter = std::min(iter, 1);  // refit the one left with all its points
    }
  }
  for (int k = 0; k < n; ++k) {
    if (rms[static_cast<size_t>(k)] <= o.max_rms_sigmas * sigma) fit.plane[fit.planes++] = hyp[k];
  }
  ClassifyEdge(&fit);
  return fit;
}

// The closest point to p of the fit's surface (a plane, or two meeting at an edge) on a face
// p's scan saw from the front, when within `band` of p (and within the fit's radius along
// it). A projection onto one plane that lands beyond the edge goes onto the edge instead.
bool Project(const VoxelFit& fit, const Eigen::Vector3d& p, const Eigen::Vector3d& view,
             double* band, Eigen::Vector3d* out) {
  bool found = false;
  for (int k = 0; k < fit.planes; ++k) {
    const Plane& pl = fit.plane[k];
    if (pl.n.dot(view) <= 0) continue;
    const Eigen::Vector3d r = p - fit.centre;
    const double dn = pl.n.dot(r);
    if (r.squaredNorm() - dn * dn > fit.radius * fit.radius) continue;
    Eigen::Vector3d q = p - pl.n.dot(p - pl.c) * pl.n;
    if (fit.edge != 0) {
      const Plane& other = fit.plane[1 - k];
      if (fit.edge * other.n.dot(q - other.c) > 0) {
        q = fit.line_point + fit.line_dir.dot(p - fit.line_point) * fit.line_dir;
      }
    }
    const double d = (q - p).norm();
    if (d <= *band) {
      *band = d;
      *out = q;
      found = true;
    }
  }
  return found;
}

}  // namespace

DenoiseResult Denoise(const std::vector<Eigen::Vector3d>& origins,
                      const std::vector<int>& scan_of_point, const DenoiseOptions& o,
                      std::vector<Eigen::Vector3d>* points) {
  DenoiseResult res;
  res.points = points->size();
  if (!o.enabled || points->empty()) return res;
  const std::vector<Eigen::Vector3d>& pts = *points;
  const size_t np = pts.size();
  std::vector<double> sigma(np);
  std::vector<Eigen::Vector3d> view(np);
  for (size_t i = 0; i < np; ++i) {
    const Eigen::Vector3d to_origin = origins[static_cast<size_t>(scan_of_point[i])] - pts[i];
    const double range = to_origin.norm();
    sigma[i] = RangeSigma(o, range);
    view[i] = range > 0 ? Eigen::Vector3d(to_origin / range) : Eigen::Vector3d::UnitZ();
  }
  // Voxels: points sorted by key (a deterministic order), one run of equal keys per voxel.
  std::vector<std::pair<uint64_t, int>> keyed(np);
  for (size_t i = 0; i < np; ++i) keyed[i] = {VoxelKey(pts[i], o.voxel_m), static_cast<int>(i)};
  std::sort(keyed.begin(), keyed.end());
  std::vector<size_t> begin;
  for (size_t i = 0; i < np; ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) begin.push_back(i);
  }
  const size_t nv = begin.size();
  begin.push_back(np);
  std::unordered_map<uint64_t, int> voxel_of_key;
  voxel_of_key.reserve(nv);
  for (size_t v = 0; v < nv; ++v) voxel_of_key[keyed[begin[v]].first] = static_cast<int>(v);

  const KdTree3d tree(pts, 12);
  const std::vector<int>& orig = tree.leaf_order();
  std::vector<VoxelFit> fits(nv);
#pragma omp parallel num_threads(o.num_threads)
  {
    std::vector<int> ball;
    Pool pool;
#pragma omp for schedule(dynamic, 64)
    for (size_t v = 0; v < nv; ++v) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      double s = 0;
      for (size_t j = begin[v]; j < begin[v + 1]; ++j) {
        c += pts[static_cast<size_t>(keyed[j].second)];
        s += sigma[static_cast<size_t>(keyed[j].second)];
      }
      const double count = static_cast<double>(begin[v + 1] - begin[v]);
      c /= count;
      s /= count;
      const double radius = std::clamp(o.radius_sigmas * s, o.min_radius_m, o.max_radius_m);
      const double reach = std::hypot(radius, 2 * o.inlier_sigmas * s);
      ball.clear();
      tree.Radius(c, reach * reach, &ball);
      std::sort(ball.begin(), ball.end());  // tree order: the same subsample on any thread
      const size_t stride =
          std::max<size_t>(1, (ball.size() + static_cast<size_t>(o.max_fit_points) - 1) /
                                  static_cast<size_t>(o.max_fit_points));
      pool.p.clear();
      pool.view.clear();
      for (size_t j = 0; j < ball.size(); j += stride) {
        const size_t i = static_cast<size_t>(orig[static_cast<size_t>(ball[j])]);
        pool.p.push_back(pts[i]);
        pool.view.push_back(view[i]);
      }
      fits[v] = FitVoxel(pool, c, s, radius, o, keyed[begin[v]].first * 0x2545F4914F6CDD1DULL);
    }
  }

  // Project: own voxel's planes first, then the 26 neighbours' (a voxel whose fit failed,
  // or a point on a face its own voxel's planes do not hold).
  std::vector<Eigen::Vector3d> out(pts);
  std::vector<char> how(np, 0);  // 0 raw, 1 own voxel, 2 neighbour
  const int64_t offs[3] = {-1, 0, 1};
#pragma omp parallel for num_threads(o.num_threads) schedule(dynamic, 64)
  for (size_t v = 0; v < nv; ++v) {
    for (size_t j = begin[v]; j < begin[v + 1]; ++j) {
      const size_t i = static_cast<size_t>(keyed[j].second);
      double band = o.max_shift_sigmas * sigma[i];
      if (Project(fits[v], pts[i], view[i], &band, &out[i])) {
        how[i] = 1;
        continue;
      }
      for (int64_t dx : offs) {
        for (int64_t dy : offs) {
          for (int64_t dz : offs) {
            if (dx == 0 && dy == 0 && dz == 0) continue;
            const Eigen::Vector3d q = pts[i] + o.voxel_m * Eigen::Vector3d(static_cast<double>(dx),
                                                                           static_cast<double>(dy),
                                                                           static_cast<double>(dz));
            const auto it = voxel_of_key.find(VoxelKey(q, o.voxel_m));
            if (it == voxel_of_key.end()) continue;
            if (Project(fits[static_cast<size_t>(it->second)], pts[i], view[i], &band, &out[i])) {
              how[i] = 2;
            }
          }
        }
      }
    }
  }

  double shift = 0, radius = 0, fit_points = 0;
  for (size_t i = 0; i < np; ++i) {
    if (how[i] == 1) ++res.projected;
    if (how[i] == 2) ++res.neighbour;
    if (how[i] == 0) ++res.kept_raw;
    if (how[i] != 0) shift += (out[i] - pts[i]).norm();
  }
  for (const VoxelFit& f : fits) {
    radius += f.radius;
    res.planes += static_cast<size_t>(f.planes);
    res.two_plane_voxels += f.planes == 2 ? 1 : 0;
    for (int k = 0; k < f.planes; ++k) fit_points += f.plane[k].inliers;
  }
  res.voxels = nv;
  const size_t moved = res.projected + res.neighbour;
  res.mean_shift_m = moved ? shift / static_cast<double>(moved) : 0.0;
  res.mean_radius_m = nv ? radius / static_cast<double>(nv) : 0.0;
  res.mean_fit_points = res.planes ? fit_points / static_cast<double>(res.planes) : 0.0;
  *points = std::move(out);
  return res;
}

DenoiseResult DenoiseScans(const std::vector<Eigen::Isometry3d>& map_from_lidar,
                           const std::vector<double>& scan_id, const DenoiseOptions& o,
                           std::vector<Eigen::Vector3d>* points, spdlog::logger* log) {
  std::vector<Eigen::Vector3d> origins;
  for (const Eigen::Isometry3d& t : map_from_lidar) origins.push_back(t.translation());
  std::vector<int> scan(scan_id.size());
  for (size_t i = 0; i < scan.size(); ++i) scan[i] = static_cast<int>(scan_id[i]);
  const DenoiseResult r = Denoise(origins, scan, o, points);
  if (log && o.enabled) {
    log->info(
        "denoise: {} points, {} onto their voxel's plane, {} onto a neighbour's, {} kept raw; "
        "{} voxels, {} planes ({} two-plane voxels), fit radius {:.1f} mm, {:.0f} points per "
        "plane, mean shift {:.2f} mm",
        r.points, r.projected, r.neighbour, r.kept_raw, r.voxels, r.planes, r.two_plane_voxels,
        1000 * r.mean_radius_m, r.mean_fit_points, 1000 * r.mean_shift_m);
  }
  return r;
}

}  // namespace hm::fine
