// The ring camera's projection Π(·; Θ), the paper's eq. (2)–(5) in OCamCalib's convention
// (issue 2, docs/calibration-format.md):
//   θ = arccos(z/|P|), φ = atan2(y, x), r(θ) = a0 + a1 θ + … + an θⁿ,
//   (u, v)ᵀ = [[c, d], [e, 1]] · r(θ) · (cos φ, sin φ)ᵀ + (u0, v0)ᵀ,
// u the row and v the column. Templated on the scalar so that Ceres can differentiate it.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "formats/calibration.h"

namespace hm {

// Π for a point in the camera frame. Returns false at the origin.
template <typename T>
bool ProjectRing(const T* P, T u0, T v0, T c, T d, T e, const T* a, int n_coeffs, T* u, T* v) {
  using std::acos;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T norm = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
  if (!(norm > T(1e-12))) return false;
  T cz = P[2] / norm;
  if (cz > T(1)) cz = T(1);
  if (cz < T(-1)) cz = T(-1);
  const T theta = acos(cz);
  const T phi = atan2(P[1], P[0]);
  T r = a[n_coeffs - 1];
  for (int i = n_coeffs - 2; i >= 0; --i) r = r * theta + a[i];  // Horner
  const T x = r * cos(phi), y = r * sin(phi);
  *u = c * x + d * y + u0;
  *v = e * x + y + v0;
  return true;
}

class RingCamera {
 public:
  explicit RingCamera(const formats::RingIntrinsics& k) : k_(k) {}

  const formats::RingIntrinsics& intrinsics() const { return k_; }

  // Pixel (u = row, v = column) of a camera-frame point; false at the origin.
  bool Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv) const;
  // Unit ray in the camera frame through pixel (u, v): inverts the affine map, then solves
  // r(θ) = ρ by Newton's method (r must increase on [0, theta_max]). False when no θ in
  // [0, theta_max] reaches ρ.
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray, double theta_max = M_PI) const;
  // r(θ) and dr/dθ.
  double Radius(double theta) const;
  double RadiusDerivative(double theta) const;

 private:
  formats::RingIntrinsics k_;
};

// True when (u, v) lies inside the ring mask [ring_min_px, ring_max_px] about (u0, v0) and
// inside the image.
bool InRing(const formats::ImageGeometry& g, const formats::RingIntrinsics& k,
            const Eigen::Vector2d& uv);

}  // namespace hm
