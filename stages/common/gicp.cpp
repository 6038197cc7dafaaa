// Gauss–Newton GICP / point-to-plane on SE(3); see gicp.h for the model.
#include "stages/common/gicp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "stages/common/geometry.h"
#include "stages/common/kdtree.h"

namespace hm {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Source points per linearization block. Blocks are summed in index order after the parallel
// loop, so the floating-point sums (and the result) do not depend on the thread count.
constexpr int kBlockSize = 256;

struct Linearization {
  Mat6 H = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  double error = 0.0;
  double sq_dist_sum = 0.0;
  int inliers = 0;

  void Add(const Linearization& o) {
    H += o.H;
    b += o.b;
    error += o.error;
    sq_dist_sum += o.sq_dist_sum;
    inliers += o.inliers;
  }
};

// IRLS weight for a residual of magnitude r [m].
double KernelWeight(RobustKernel kernel, double c, double r) {
  switch (kernel) {
    case RobustKernel::kHuber:
      return r <= c ? 1.0 : c / r;
    case RobustKernel::kCauchy:
      return 1.0 / (1.0 + (r / c) * (r / c));
    case RobustKernel::kNone:
      break;
  }
  return 1.0;
}

// SE(3) exponential of δ = [ω; ρ]: rotation Exp(ω), translation V(ω)·ρ.
Eigen::Isometry3d ExpSE3(const Vec6& delta) {
  const Eigen::Vector3d w = delta.head<3>();
  const Eigen::Vector3d rho = delta.tail<3>();
  const double theta = w.norm();
  const Eigen::Matrix3d W = Skew(w);
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  if (theta > 1e-10) {
    const double t2 = theta * theta;
    V += (1.0 - std::cos(theta)) / t2 * W + (theta - std::sin(theta)) / (t2 * theta) * W * W;
  } else {
    V += 0.5 * W;  // first order of the series; the next term is below rounding here
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(w);
  T.translation() = V * rho;
  return T;
}

// Pairs every source point with its nearest target point at pose T and sums the normal
// equations of the linearized cost. `partner` holds each source point's previous partner (−1
// for none) as a search hint and is updated; `blocks` is scratch reused across iterations.
Linearization Linearize(const GicpCloud& target, const GicpCloud& source,
                        const Eigen::Isometry3d& T, const GicpOptions& o, std::vector<int>* partner,
                        std::vector<Linearization>* blocks) {
  const int n = static_cast<int>(source.size());
  const int num_blocks = (n + kBlockSize - 1) / kBlockSize;
  blocks->assign(static_cast<size_t>(num_blocks), Linearization{});
  const Eigen::Matrix3d R = T.linear();
  const double max_sq = o.max_correspondence_distance_m * o.max_correspondence_distance_m;
  const bool gicp = o.factor == GicpFactor::kGicp;

#pragma omp parallel for schedule(dynamic, 4) num_threads(o.num_threads)
  for (int blk = 0; blk < num_blocks; ++blk) {
    Linearization& acc = (*blocks)[static_cast<size_t>(blk)];
    const int end = std::min(n, (blk + 1) * kBlockSize);
    for (int i = blk * kBlockSize; i < end; ++i) {
      const Eigen::Vector3d& s = source.points()[i];
      const Eigen::Vector3d q = T * s;
      int& j = (*partner)[static_cast<size_t>(i)];
      double sq = 0.0;
      if (!target.tree().Nearest(q, max_sq, j, &j, &sq)) {
        j = -1;
        continue;
      }
      const Eigen::Vector3d r = target.points()[j] - q;
      // r(δ) = t − T·Exp(δ)·s ≈ r + R[s]×ω − Rρ.
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = R * Skew(s);
      J.rightCols<3>() = -R;
      if (gicp) {
        const Eigen::Matrix3d C =
            target.covariances()[j] + R * source.covariances()[i] * R.transpose();
        const Eigen::Matrix3d W = C.inverse();
        const double w = KernelWeight(o.robust_kernel, o.robust_kernel_width_m, r.norm());
        const Eigen::Matrix<double, 6, 3> JtW = w * J.transpose() * W;
        acc.H.noalias() += JtW * J;
        acc.b.noalias() += JtW * r;
        acc.error += w * r.dot(W * r);
      } else {
        const Eigen::Vector3d& normal = target.normals()[j];
        const double rn = normal.dot(r);
        const Vec6 Jn = J.transpose() * normal;
        const double w = KernelWeight(o.robust_kernel, o.robust_kernel_width_m, std::abs(rn));
        acc.H.noalias() += w * Jn * Jn.transpose();
        acc.b.noalias() += w * rn * Jn;
        acc.error += w * rn * rn;
      }
      acc.sq_dist_sum += sq;
      ++acc.inliers;
    }
  }
  Linearization total;
  for (const Linearization& blk : *blocks) total.Add(blk);
  return total;
}

}  // namespace

bool GicpOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (factor != GicpFactor::kGicp && factor != GicpFactor::kPointToPlane) {
    return fail("factor: not a GicpFactor value");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(max_correspondence_distance_m > 0.0) || !std::isfinite(max_correspondence_distance_m)) {
    return fail("max_correspondence_distance_m must be a finite value > 0");
  }
  if (num_neighbors < 3) return fail("num_neighbors must be >= 3 (a plane needs 3 points)");
  if (!(covariance_epsilon > 0.0 && covariance_epsilon <= 1.0)) {
    return fail("covariance_epsilon must be in (0, 1]");
  }
  if (!(rotation_epsilon_rad > 0.0)) return fail("rotation_epsilon_rad must be > 0");
  if (!(translation_epsilon_m > 0.0)) return fail("translation_epsilon_m must be > 0");
  if (!(damping >= 0.0) || !std::isfinite(damping)) return fail("damping must be >= 0");
  if (robust_kernel != RobustKernel::kNone && robust_kernel != RobustKernel::kHuber &&
      robust_kernel != RobustKernel::kCauchy) {
    return fail("robust_kernel: not a RobustKernel value");
  }
  if (robust_kernel != RobustKernel::kNone &&
      (!(robust_kernel_width_m > 0.0) || !std::isfinite(robust_kernel_width_m))) {
    return fail("robust_kernel_width_m must be > 0 when a robust kernel is on");
  }
  if (min_inliers < 6) return fail("min_inliers must be >= 6 (six unknowns)");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

GicpResult AlignGicp(const GicpCloud& target, const GicpCloud& source,
                     const Eigen::Isometry3d& initial_target_from_source,
                     const GicpOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("AlignGicp: " + why);
  GicpResult result;
  Eigen::Isometry3d T = initial_target_from_source;
  std::vector<Linearization> blocks;
  std::vector<int> partner(source.size(), -1);
  Linearization lin;
  bool lin_at_T = false;  // whether `lin` was computed at the current T
  result.message = "reached max_iterations without converging";

  for (int iter = 0; iter < options.max_iterations; ++iter) {
    lin = Linearize(target, source, T, options, &partner, &blocks);
    lin_at_T = true;
    if (lin.inliers < options.min_inliers) {
      result.message = "only " + std::to_string(lin.inliers) + " pairs within " +
                       std::to_string(options.max_correspondence_distance_m) + " m (min_inliers " +
                       std::to_string(options.min_inliers) + ")";
      break;
    }
    const Mat6 A = lin.H + options.damping * Mat6::Identity();
    const Eigen::LDLT<Mat6> ldlt(A);
    const Vec6 delta = ldlt.solve(-lin.b);
    if (ldlt.info() != Eigen::Success || !delta.allFinite()) {
      result.message = "singular normal equations (degenerate geometry)";
      break;
    }
    T = T * ExpSE3(delta);
    // Renormalize so that rounding in the repeated products never lets R drift off SO(3).
    T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
    lin_at_T = false;
    result.iterations = iter + 1;
    if (delta.head<3>().norm() < options.rotation_epsilon_rad &&
        delta.tail<3>().norm() < options.translation_epsilon_m) {
      result.converged = true;
      result.message = "converged";
      break;
    }
  }

  // Report inliers, errors and the information at the returned pose, not one step before it.
  if (!lin_at_T) lin = Linearize(target, source, T, options, &partner, &blocks);
  if (result.converged && lin.inliers < options.min_inliers) {
    result.converged = false;
    result.message =
        "converged step, but only " + std::to_string(lin.inliers) + " pairs at the final pose";
  }
  result.target_from_source = T;
  result.num_inliers = lin.inliers;
  result.fitness = lin.inliers > 0 ? lin.sq_dist_sum / lin.inliers : 0.0;
  result.final_error = lin.error;
  result.hessian = lin.H;
  return result;
}

}  // namespace hm
