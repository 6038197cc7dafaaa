#include "tests/support/ring_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stages/common/camera_model.h"

namespace hm::test {
namespace {

// Slab test: entry and exit distance of a ray through a box.
bool Slab(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t0,
          double* t1) {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    lo = std::max(lo, a);
    hi = std::min(hi, c);
  }
  *t0 = lo;
  *t1 = hi;
  return hi >= lo;
}

bool OnBox(const SceneBox& b, const Eigen::Vector3d& p, double eps) {
  const bool inside =
      (p.array() >= b.lo.array() - eps).all() && (p.array() <= b.hi.array() + eps).all();
  if (!inside) return false;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(p[k] - b.lo[k]) < eps || std::abs(p[k] - b.hi[k]) < eps) return true;
  }
  return false;
}

}  // namespace

bool RingScene::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double* dist,
                     int* id) const {
  const Eigen::Vector3d d = dir.normalized();
  double best = std::numeric_limits<double>::infinity();
  int best_id = -2;
  double t0 = 0, t1 = 0;
  if (Slab(room, o, d, &t0, &t1) && t1 > 0) {
    best = t1;
    best_id = -1;
  }
  for (size_t i = 0; i < solids.size(); ++i) {
    if (Slab(solids[i], o, d, &t0, &t1) && t0 > 1e-9 && t0 < best) {
      best = t0;
      best_id = static_cast<int>(i);
    }
  }
  if (best_id == -2) return false;
  *dist = best;
  *id = best_id;
  return true;
}

Eigen::Vector3d RingScene::Albedo(int id, const Eigen::Vector3d& p) const {
  const SceneBox& b = id < 0 ? room : solids[static_cast<size_t>(id)];
  if (!b.checker) return b.albedo;
  // Cells of 0.5 m; the small shift keeps surface points off the cell borders' ambiguity.
  const long parity = static_cast<long>(std::floor(p.x() / 0.5 + 1e-6)) +
                      static_cast<long>(std::floor(p.y() / 0.5 + 1e-6)) +
                      static_cast<long>(std::floor(p.z() / 0.5 + 1e-6));
  return (parity % 2 == 0) ? b.albedo : Eigen::Vector3d(0.5 * b.albedo);
}

int RingScene::SurfaceOf(const Eigen::Vector3d& p) const {
  for (size_t i = 0; i < solids.size(); ++i) {
    if (OnBox(solids[i], p, 1e-3)) return static_cast<int>(i);
  }
  return OnBox(room, p, 1e-3) ? -1 : -2;
}

bool RingScene::Visible(const Eigen::Vector3d& camera_pos, const Eigen::Vector3d& p) const {
  double dist = 0;
  int id = 0;
  const Eigen::Vector3d d = p - camera_pos;
  if (!Cast(camera_pos, d, &dist, &id)) return false;
  return dist > d.norm() - 0.02;
}

formats::Calibration SmallRingCalibration(int rows, int cols) {
  formats::Calibration cal;
  const double s = rows / 2048.0;
  cal.intrinsics.u0 = (rows - 1) / 2.0;
  cal.intrinsics.v0 = (cols - 1) / 2.0;
  cal.intrinsics.a = {-230 * s, 520 * s, 10 * s};
  cal.image.rows = rows;
  cal.image.cols = cols;
  RingCamera cam(cal.intrinsics);
  cal.image.ring_min_px = cam.Radius(58 * M_PI / 180);
  cal.image.ring_max_px = cam.Radius(122 * M_PI / 180);
  return cal;
}

std::vector<uint8_t> RenderRing(const RingScene& s, const formats::Calibration& cal,
                                const Eigen::Isometry3d& map_from_camera, double gain) {
  const Eigen::Vector3d pos = map_from_camera.translation();
  const int rows = cal.image.rows, cols = cal.image.cols;
  std::vector<uint8_t> out(static_cast<size_t>(rows) * cols * 3, 0);
  RingCamera cam(cal.intrinsics);
  for (int u = 0; u < rows; ++u) {
    for (int v = 0; v < cols; ++v) {
      const Eigen::Vector2d uv(u, v);
      if (!InRing(cal.image, cal.intrinsics, uv)) continue;
      Eigen::Vector3d ray;
      if (!cam.Unproject(uv, &ray, M_PI)) continue;
      double dist = 0;
      int id = 0;
      const Eigen::Vector3d d = map_from_camera.linear() * ray.normalized();
      if (!s.Cast(pos, d, &dist, &id)) continue;
      const Eigen::Vector3d a = gain * s.Albedo(id, pos + dist * d);
      for (int c = 0; c < 3; ++c) {
        const double dn = 255.0 * std::pow(std::clamp(a[c], 0.0, 1.0), 1.0 / s.gamma);
        out[(static_cast<size_t>(u) * cols + v) * 3 + c] = static_cast<uint8_t>(std::lround(dn));
      }
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> ScanScene(const RingScene& s, const Eigen::Vector3d& pos,
                                       double step_deg, double el_min_deg, double el_max_deg) {
  std::vector<Eigen::Vector3d> pts;
  const double k = M_PI / 180;
  for (double el = el_min_deg; el <= el_max_deg + 1e-9; el += step_deg) {
    for (double az = 0; az < 360 - 1e-9; az += step_deg) {
      const Eigen::Vector3d d(std::cos(el * k) * std::cos(az * k),
                              std::cos(el * k) * std::sin(az * k), std::sin(el * k));
      double dist = 0;
      int id = 0;
      if (s.Cast(pos, d, &dist, &id)) pts.push_back(pos + dist * d);
    }
  }
  return pts;
}

Eigen::Vector3d LabFromLinear(const Eigen::Vector3d& rgb) {
  Eigen::Matrix3d m;
  m << 0.4124564, 0.3575761, 0.1804375, 0.2126729, 0.7151522, 0.0721750, 0.0193339, 0.1191920,
      0.9503041;
  const Eigen::Vector3d xyz = m * rgb;
  const Eigen::Vector3d white(0.95047, 1.0, 1.08883);
  auto f = [](double t) {
    const double d = 6.0 / 29.0;
    return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
  };
  const double fx = f(xyz.x() / white.x()), fy = f(xyz.y() / white.y());
  const double fz = f(xyz.z() / white.z());
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

Eigen::Vector3d LabFrom8Bit(const uint8_t* rgb, double gamma) {
  Eigen::Vector3d lin;
  for (int c = 0; c < 3; ++c) lin[c] = std::pow(rgb[c] / 255.0, gamma);
  return LabFromLinear(lin);
}

}  // namespace hm::test
