// Internal to the calibrate solver (solver.cpp, solver_tools.cpp): the residuals of the solve,
// read by Ceres' autodiff, and the parameter blocks. Includes Ceres; not for other modules.
#pragma once

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "stages/calibrate/solver.h"
#include "stages/common/camera_model.h"

namespace hm::calibrate::internal {

using Grid = ceres::Grid2D<double, 1>;
using Interp = ceres::BiCubicInterpolator<Grid>;

// Everything a residual reads from the KDE grid.
struct Density {
  explicit Density(const KdeGrid& g)
      : grid(g), data(g.values.data(), 0, g.rows, 0, g.cols), interp(data) {}
  const KdeGrid& grid;
  Grid data;
  Interp interp;
};

// Π(R P + t) of eq. (2)-(5) from the parameter blocks x (the order below) with the image
// rotation α held fixed; false when P does not project.
template <typename T>
bool ProjectBlocks(T const* const* x, const Eigen::Vector3d& p, int n_coeffs, double alpha, T* u,
                   T* v) {
  const Eigen::Map<const Eigen::Quaternion<T>> q(x[0]);
  const Eigen::Matrix<T, 3, 1> pc =
      q * p.cast<T>() + Eigen::Map<const Eigen::Matrix<T, 3, 1>>(x[1]);
  const T d = x[3][1] - T(alpha), e = x[3][1] + T(alpha);
  return ProjectRing(pc.data(), x[2][0], x[2][1], x[3][0], d, e, x[4], n_coeffs, u, v);
}

// Block order: quaternion (x, y, z, w), t, centre (u0, v0), affine (c, s), a0 … an.
// The affine [[c, d], [e, 1]] of eq. (5) has an antisymmetric part α = (e − d)/2 that is an
// image rotation, i.e. the same as a rotation of the camera about its optical axis: the two
// cannot be told apart from any image. The solve fixes this gauge by holding α at the initial
// guess's value (d = s − α, e = s + α) and lets R carry the rotation about the axis.
struct KdeResidual {
  const Density* density;
  Eigen::Vector3d p;
  int n_coeffs;
  double alpha;
  double saturation;  // > 0: r = exp(−f / (saturation · line density)); 0: r = 1 − f/f_max

  template <typename T>
  bool operator()(T const* const* x, T* r) const {
    T u, v;
    if (!ProjectBlocks(x, p, n_coeffs, alpha, &u, &v)) {
      r[0] = T(1);
      return true;
    }
    const KdeGrid& g = density->grid;
    const T off(0.5 * (g.step - 1));
    T f;
    density->interp.Evaluate((u - off) / T(g.step), (v - off) / T(g.step), &f);
    if (saturation > 0) {
      // Saturating: a point on one edge scores nearly as well as one in dense clutter, so
      // clutter the LiDAR does not see (texture) cannot pull the projected points into it.
      r[0] = exp(-f / T(saturation * g.line_value));
    } else {
      r[0] = T(1) - f / T(g.max_value);
    }
    return true;
  }
};

// Point-to-edge refinement: the normal distance [px] of Π(R P + t) from the associated camera
// edge point q (the line through q across its gradient n). Near the optimum this is what the
// KDE's gradient approximates as h → 0, without the KDE's pull toward dense clutter.
struct EdgeResidual {
  Eigen::Vector3d p;
  Eigen::Vector2d q, n;
  int n_coeffs;
  double alpha;

  template <typename T>
  bool operator()(T const* const* x, T* r) const {
    T u, v;
    if (!ProjectBlocks(x, p, n_coeffs, alpha, &u, &v)) {
      r[0] = T(0);
      return true;
    }
    r[0] = T(n[0]) * (u - T(q[0])) + T(n[1]) * (v - T(q[1]));
    return true;
  }
};

inline ceres::LossFunction* MakeLoss(const std::string& name, double scale) {
  if (name == "cauchy") return new ceres::CauchyLoss(scale);
  if (name == "huber") return new ceres::HuberLoss(scale);
  if (name == "none") return nullptr;
  throw std::invalid_argument("unknown robust loss '" + name + "' (cauchy | huber | none)");
}

inline bool ProjectInRing(const formats::Calibration& cal, const Eigen::Vector3d& p,
                          Eigen::Vector2d* uv) {
  const RingCamera cam(cal.intrinsics);
  return cam.Project(cal.camera_from_lidar * p, uv) && InRing(cal.image, cal.intrinsics, *uv);
}

// The parameter blocks of one calibration.
struct Params {
  explicit Params(const formats::Calibration& c) {
    const Eigen::Quaterniond qd(c.camera_from_lidar.linear());
    q[0] = qd.x(), q[1] = qd.y(), q[2] = qd.z(), q[3] = qd.w();
    for (int i = 0; i < 3; ++i) t[i] = c.camera_from_lidar.translation()[i];
    centre[0] = c.intrinsics.u0, centre[1] = c.intrinsics.v0;
    affine[0] = c.intrinsics.c;
    affine[1] = 0.5 * (c.intrinsics.d + c.intrinsics.e);
    alpha = 0.5 * (c.intrinsics.e - c.intrinsics.d);
    a = c.intrinsics.a;
  }
  void To(formats::Calibration* c) const {
    const Eigen::Quaterniond qd(q[3], q[0], q[1], q[2]);
    c->camera_from_lidar.linear() = qd.normalized().toRotationMatrix();
    c->camera_from_lidar.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    c->intrinsics.u0 = centre[0], c->intrinsics.v0 = centre[1];
    c->intrinsics.c = affine[0];
    c->intrinsics.d = affine[1] - alpha;
    c->intrinsics.e = affine[1] + alpha;
    c->intrinsics.a = a;
  }
  double q[4], t[3], centre[2], affine[2], alpha;
  std::vector<double> a;
};

}  // namespace hm::calibrate::internal
