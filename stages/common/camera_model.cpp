#include "stages/common/camera_model.h"

namespace hm {

double RingCamera::Radius(double theta) const {
  double r = 0;
  for (int i = int(k_.a.size()) - 1; i >= 0; --i) r = r * theta + k_.a[i];
  return r;
}

double RingCamera::RadiusDerivative(double theta) const {
  double dr = 0;
  for (int i = int(k_.a.size()) - 1; i >= 1; --i) dr = dr * theta + i * k_.a[i];
  return dr;
}

bool RingCamera::Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv) const {
  return ProjectRing<double>(p.data(), k_.u0, k_.v0, k_.c, k_.d, k_.e, k_.a.data(),
                             int(k_.a.size()), &(*uv)[0], &(*uv)[1]);
}

bool RingCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray,
                           double theta_max) const {
  // Invert [[c, d], [e, 1]]: (x, y) = A⁻¹ (u − u0, v − v0).
  const double du = uv[0] - k_.u0, dv = uv[1] - k_.v0;
  const double det = k_.c - k_.d * k_.e;
  const double x = (du - k_.d * dv) / det;
  const double y = (-k_.e * du + k_.c * dv) / det;
  const double rho = std::hypot(x, y);
  const double phi = std::atan2(y, x);
  // Newton from a linear guess; fall back to bisection when a step leaves the bracket.
  double lo = 0, hi = theta_max;
  if ((Radius(lo) - rho) * (Radius(hi) - rho) > 0) return false;
  double theta = k_.a.size() > 1 && k_.a[1] != 0 ? (rho - k_.a[0]) / k_.a[1] : 0.5 * theta_max;
  if (!(theta > lo && theta < hi)) theta = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double f = Radius(theta) - rho;
    if (std::abs(f) < 1e-10) break;
    if ((Radius(lo) - rho) * f < 0)
      hi = theta;
    else
      lo = theta;
    const double df = RadiusDerivative(theta);
    double next = df != 0 ? theta - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    theta = next;
  }
  *ray = Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
  return true;
}

bool InRing(const formats::ImageGeometry& g, const formats::RingIntrinsics& k,
            const Eigen::Vector2d& uv) {
  if (uv[0] < 0 || uv[1] < 0 || uv[0] > g.rows - 1 || uv[1] > g.cols - 1) return false;
  const double r = std::hypot(uv[0] - k.u0, uv[1] - k.v0);
  return r >= g.ring_min_px && r <= g.ring_max_px;
}

}  // namespace hm
