// A small analytic scene for colourization tests: a room (the inside of a box) with checkered,
// coloured walls and solid boxes in it, rendered exactly through the ring-camera model
// (RingCamera::Unproject per pixel) and scanned by an ideal LiDAR from given positions. The
// truth at any point is known in closed form: which surface it lies on and its albedo.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/calibration.h"

namespace hm::test {

struct SceneBox {
  Eigen::Vector3d lo, hi;  // axis-aligned [m]
  Eigen::Vector3d albedo;  // linear RGB reflectance [0, 1]
  bool checker = false;    // alternate albedo and 0.5 * albedo in 0.5 m cells
};

struct RingScene {
  SceneBox room;                 // rays from inside hit its walls
  std::vector<SceneBox> solids;  // occluders / furniture
  double gamma = 2.2;            // image encoding: DN = 255 * albedo^(1 / gamma)

  // First hit along a ray: distance [m] and the surface id (-1 room, >= 0 solid); false when
  // nothing is hit.
  bool Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double* dist, int* id) const;
  // Albedo of the surface `id` at point p.
  Eigen::Vector3d Albedo(int id, const Eigen::Vector3d& p) const;
  // Which surface a point on some surface lies on (within 1 mm), -2 when none.
  int SurfaceOf(const Eigen::Vector3d& p) const;
  // True when the camera at `camera_pos` sees p directly (first hit within 2 cm of p).
  bool Visible(const Eigen::Vector3d& camera_pos, const Eigen::Vector3d& p) const;
};

// Calibration of a small ring camera (rows x cols, r(θ) of the simulator scaled, optical axis
// up, ring for θ in [58°, 122°]); camera_from_lidar is identity.
formats::Calibration SmallRingCalibration(int rows, int cols);

// 8-bit RGB (interleaved, row-major) of the scene seen by a camera at pose map_from_camera;
// pixels outside the ring are 0. `gain` scales the albedo before encoding (an exposure).
std::vector<uint8_t> RenderRing(const RingScene& s, const formats::Calibration& cal,
                                const Eigen::Isometry3d& map_from_camera, double gain = 1.0);

// Points where an ideal LiDAR at `pos` hits the scene, on a grid of `step_deg` in azimuth and
// elevation over elevations [el_min_deg, el_max_deg].
std::vector<Eigen::Vector3d> ScanScene(const RingScene& s, const Eigen::Vector3d& pos,
                                       double step_deg, double el_min_deg, double el_max_deg);

// CIE L*a*b* (D65, sRGB primaries) of a linear RGB colour, and of an 8-bit value encoded
// with `gamma`; CIE76 ΔE is the Euclidean distance of two Lab vectors.
Eigen::Vector3d LabFromLinear(const Eigen::Vector3d& rgb);
Eigen::Vector3d LabFrom8Bit(const uint8_t* rgb, double gamma);

}  // namespace hm::test
