// Generalized ICP (Segal et al., RSS 2009) and point-to-plane ICP: the registration core of
// calibrate, fine and register. Pure algorithm: clouds in, a pose and its information out.
//
// Each point carries a covariance from its k nearest neighbours, regularized to a plane
// (eigenvalues ε, 1, 1). A pair (target point t, transformed source point T·s) costs
//   GICP:           rᵀ (Σ_t + R Σ_s Rᵀ)⁻¹ r,   r = t − T·s
//   point-to-plane: (n_tᵀ r)²,                 n_t = normal of the target point,
// and Gauss–Newton (with Levenberg damping) minimizes the sum on SE(3) with the right
// perturbation T ← T · Exp(δ), δ = [ω; ρ] (rotation first, as MakeIsometry in geometry.h).
// Correspondences are re-found every iteration on a k-d tree (exact nearest points, most of
// them certified by a walk on the cloud's k-neighbour graph); the linearization is summed in
// fixed blocks of source points, so the result is bit-identical for any num_threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace hm {

class KdTree3d;

enum class GicpFactor { kGicp, kPointToPlane };
enum class RobustKernel { kNone, kHuber, kCauchy };

// No field has a default here (configs/defaults.yaml holds them): value-initialize with `{}`
// and set every field. A zero left behind fails Check() wherever zero is not meaningful; the
// zero of the enums (kGicp, kNone), of damping and of the kernel width are valid choices.
struct GicpOptions {
  GicpFactor factor;   // plane-to-plane GICP or point-to-plane ICP
  int max_iterations;  // Gauss–Newton iterations; reaching it is "not converged" [count] ≥ 1
  double max_correspondence_distance_m;  // pairs farther apart at the current pose are
                                         // ignored [m] > 0
  int num_neighbors;                     // k nearest neighbours (self included) for each
                                         // point's covariance and normal [count] ≥ 3
  double covariance_epsilon;     // GICP's plane regularization: the smallest eigenvalue relative
                                 // to the other two [unitless] in (0, 1]
  double rotation_epsilon_rad;   // converged when the step's rotation is below this [rad] > 0
  double translation_epsilon_m;  // ... and its translation below this [m] > 0
  double damping;  // λ added to the Hessian's diagonal before each solve, so that a direction
                   // the geometry leaves free takes no wild step [unitless] ≥ 0
  RobustKernel robust_kernel;    // reweighting of each pair by its residual (IRLS)
  double robust_kernel_width_m;  // kernel scale c on |r| (GICP) or |n·r| (point-to-plane) [m];
                                 // > 0 unless robust_kernel is kNone
  int min_inliers;  // fewer pairs than this at any iteration: not converged [count] ≥ 6
  int num_threads;  // threads for covariances and linearization (gicp_parallel.h; serial
                    // inside an enclosing OpenMP region) [count] ≥ 1

  bool Check(std::string* why) const;
};

// A cloud made ready for registration, as target or source: points, a k-d tree over them,
// per-point regularized covariances and unit normals. Prepare once, register many times.
// The points are kept in the tree's leaf order (spatially coherent, which is what makes the
// per-point loops cache-friendly); input_index()[i] is the caller's index of points()[i].
class GicpCloud {
 public:
  // Uses num_neighbors, covariance_epsilon and num_threads of `options` (which must pass
  // Check). Throws std::invalid_argument when the cloud has fewer than num_neighbors points
  // or a point that is not finite.
  GicpCloud(std::vector<Eigen::Vector3d> points, const GicpOptions& options);
  ~GicpCloud();
  GicpCloud(GicpCloud&&) noexcept;
  GicpCloud& operator=(GicpCloud&&) noexcept;

  size_t size() const;
  const std::vector<Eigen::Vector3d>& points() const;
  const std::vector<int>& input_index() const;
  const std::vector<Eigen::Matrix3d>& covariances() const { return covariances_; }
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }
  const KdTree3d& tree() const { return *tree_; }

 private:
  std::vector<Eigen::Matrix3d> covariances_;
  std::vector<Eigen::Vector3d> normals_;
  std::unique_ptr<KdTree3d> tree_;
};

struct GicpResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  bool converged = false;    // the step fell below both epsilons with enough inliers
  int iterations = 0;        // Gauss–Newton steps taken
  int num_inliers = 0;       // pairs within max_correspondence_distance_m at the final pose
  double fitness = 0.0;      // mean squared distance |t − T·s|² of those pairs [m²]
  double final_error = 0.0;  // the (kernel-weighted) objective at the final pose: sum over
                             // pairs of the cost above [m² for point-to-plane; unitless
                             // Mahalanobis for GICP, whose covariances are scale-free]
  // JᵀWJ at the final pose in the tangent δ = [ω; ρ] of the right perturbation: the
  // information matrix of target_from_source for a pose graph (up to the noise scale).
  Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
  std::string message;  // why it stopped, for logs
};

// Registers `source` onto `target` starting from `initial_target_from_source`. Throws
// std::invalid_argument when `options` fails Check.
GicpResult AlignGicp(const GicpCloud& target, const GicpCloud& source,
                     const Eigen::Isometry3d& initial_target_from_source,
                     const GicpOptions& options);

// Centroid of the points in each cubic voxel of edge `voxel_size_m` [m] > 0. Output is sorted
// by voxel, hence deterministic. Throws std::invalid_argument for a bad size or a cloud that
// spans more than 2²⁰ voxels along an axis.
std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size_m);
// The same with the grid's axes the rows of `grid_from_points` (a rotation).
std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_size_m,
                                             const Eigen::Matrix3d& grid_from_points);

// A fixed rotation far from every axis-aligned frame, for voxel grids. The centroid of a voxel
// that a noisy plane crosses is pulled towards the voxel's middle along the plane's normal; when
// the plane is parallel to the grid (a building's walls, floor and ceiling in a levelled frame)
// every voxel is crossed at the same offset and the pulls add up to a shift of the whole plane
// (a few mm for 1-2 cm of noise at 3 cm voxels). A grid oblique to the plane is crossed at
// every offset along it, and the pulls cancel.
Eigen::Matrix3d ObliqueGrid();

}  // namespace hm
