// One view's projection of a map point for the colourization (colorize.cpp): inline, as it
// runs twice per point and view. Pure algorithm: no files, no options parsing.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "formats/calibration.h"
#include "stages/export/colorize.h"
#include "stages/export/colorize_blocks.h"

namespace hm::exporter {

// One point as one view sees it.
struct Projection {
  long cell = -1;              // z-buffer cell index, < 0 when the point is not in this view
  float u = 0, v = 0;          // pixel (row, column)
  float range = 0;             // [m]
  float res_min = 0;           // smaller ring resolution at the point [px/rad]
  float splat_r = 0;           // splat semi-axis along the ring's radius [cells]
  float splat_t = 0;           // splat semi-axis along the ring's circles [cells]
  float dir_u = 1, dir_v = 0;  // unit vector from the image centre to the point
};

// What a view needs of its camera to project points.
struct ViewGeometry {
  const formats::ImageGeometry* g;
  const formats::RingIntrinsics* k;
  const ColorizeOptions* o;
  long grid_cols;
};

// Π of eq. 2–5 (ProjectRing) of camera-frame point p whose z-buffer disc is `radius` [m]; false
// when p is out of range or out of the image. r(θ) and r'(θ) come from one Horner pass and
// cos φ, sin φ, sin θ as ratios: the transcendental calls of the generic projection (acos twice,
// atan2, sincos, sin, hypot) were half of a view's time on the demo fine map.
inline bool ProjectPoint(const ViewGeometry& vg, const Eigen::Vector3d& p, float radius,
                         Projection* pr) {
  const formats::RingIntrinsics& k = *vg.k;
  const ColorizeOptions& o = *vg.o;
  const double r = p.norm();
  if (r < o.min_range_m || r > o.max_range_m || !(r > 1e-12)) return false;
  const double rxy = std::sqrt(p.x() * p.x() + p.y() * p.y());
  const double theta = std::acos(std::clamp(p.z() / r, -1.0, 1.0));
  const double* poly = k.a.data();
  const int na = static_cast<int>(k.a.size());
  double rad = poly[na - 1], drad = 0;
  for (int j = na - 2; j >= 0; --j) {
    drad = drad * theta + rad;
    rad = rad * theta + poly[j];
  }
  const double cphi = rxy > 0 ? p.x() / rxy : 1.0, sphi = rxy > 0 ? p.y() / rxy : 0.0;
  const double x = rad * cphi, y = rad * sphi;
  const double u = k.c * x + k.d * y + k.u0, v = k.e * x + y + k.v0;
  if (u < 0 || v < 0 || u > vg.g->rows - 1 || v > vg.g->cols - 1) return false;
  const double radial = std::abs(drad);
  const double s = rxy / r;  // sin θ
  const double tangential = s > 1e-9 ? std::abs(rad) / s : radial;
  // The footprint of a disc of point_radius_m facing the camera: an ellipse in the image
  // whose axes follow the ring's radial and tangential resolution.
  const double ang = radius / r;  // [rad]
  const double du0 = u - k.u0, dv0 = v - k.v0;
  const double rho = std::sqrt(du0 * du0 + dv0 * dv0);
  pr->cell = static_cast<long>(u / o.zbuffer_cell_px) * vg.grid_cols +
             static_cast<long>(v / o.zbuffer_cell_px);
  pr->u = static_cast<float>(u);
  pr->v = static_cast<float>(v);
  pr->range = static_cast<float>(r);
  pr->res_min = static_cast<float>(std::min(radial, tangential));
  const double cap = o.max_splat_cells;
  pr->splat_r = static_cast<float>(std::min(cap, ang * radial / o.zbuffer_cell_px));
  pr->splat_t = static_cast<float>(std::min(cap, ang * tangential / o.zbuffer_cell_px));
  pr->dir_u = 1;
  pr->dir_v = 0;
  if (rho > 1e-9) {
    pr->dir_u = static_cast<float>(du0 / rho);
    pr->dir_v = static_cast<float>(dv0 / rho);
  }
  return true;
}

// Whether a view may see some of block b: its bounding sphere against the range and the polar
// band `in_band` accepts. `c` is the block's centre in the camera frame.
template <typename Band>
bool MaySee(const PointBlocks::Block& b, const Eigen::Vector3d& c, const ColorizeOptions& o,
            Band in_band) {
  const double d = c.norm();
  if (d - b.radius > o.max_range_m || d + b.radius < o.min_range_m) return false;
  if (d <= b.radius) return true;  // the camera is inside the sphere: every direction
  const double theta = std::acos(std::clamp(c.z() / d, -1.0, 1.0));
  const double half = std::asin(b.radius / d);
  return in_band(theta - half, theta + half);
}

}  // namespace hm::exporter
