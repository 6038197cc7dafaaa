// A checkerboard rendered by the ring-camera model (stages/common/camera_model.h) for the
// intrinsics tests: each pixel's 4×4 sub-samples are unprojected, intersected with the board
// plane and shaded, so the image is the box-filtered projection with known corners.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "formats/calibration.h"
#include "stages/intrinsics/intrinsics.h"

namespace hm::test {

// The board (BoardSpec::Points frame) at camera_from_board, drawn onto `image` (which must be
// sized and filled with the background already). Squares black 30 / white 220 with a white
// margin of one square; `noise_dn` adds Gaussian noise (seeded) to the pixels drawn.
void RenderBoard(const formats::RingIntrinsics& k, const intrinsics::BoardSpec& board,
                 const Eigen::Isometry3d& camera_from_board, double noise_dn, unsigned seed,
                 intrinsics::GrayImage* image);

// The true corners (u, v) of the board at that pose; false when one does not project.
bool TrueCorners(const formats::RingIntrinsics& k, const intrinsics::BoardSpec& board,
                 const Eigen::Isometry3d& camera_from_board, std::vector<Eigen::Vector2d>* uv);

// A pose that puts the board's centre at `distance_m` along the direction (azimuth φ from +x,
// angle θ from the optical axis), facing the camera, then tilted by `tilt_deg` about its own x
// and `roll_deg` about its normal.
Eigen::Isometry3d BoardFacing(const intrinsics::BoardSpec& board, double theta_deg, double phi_deg,
                              double distance_m, double tilt_deg, double roll_deg);

}  // namespace hm::test
