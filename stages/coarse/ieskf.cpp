#include "stages/coarse/ieskf.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "stages/common/geometry.h"

namespace hm::coarse {

NavState BoxPlus(const NavState& x, const Vector18d& d) {
  NavState y = x;
  y.R = x.R * ExpSO3(d.segment<3>(0));
  y.p += d.segment<3>(3);
  y.v += d.segment<3>(6);
  y.bg += d.segment<3>(9);
  y.ba += d.segment<3>(12);
  y.g += d.segment<3>(15);
  return y;
}

Vector18d BoxMinus(const NavState& x, const NavState& y) {
  Vector18d d;
  d.segment<3>(0) = LogSO3(y.R.transpose() * x.R);
  d.segment<3>(3) = x.p - y.p;
  d.segment<3>(6) = x.v - y.v;
  d.segment<3>(9) = x.bg - y.bg;
  d.segment<3>(12) = x.ba - y.ba;
  d.segment<3>(15) = x.g - y.g;
  return d;
}

ImuInit StaticInit(const std::vector<formats::ImuSample>& imu, const CoarseOptions& o) {
  ImuInit r;
  if (imu.empty())
    throw DataError("no IMU samples (static initialization needs " +
                    std::to_string(o.init_min_samples) + ")");
  const double t_end = imu.front().stamp + o.init_duration_s;
  Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sa = Eigen::Vector3d::Zero();
  size_t n = 0;
  while (n < imu.size() && imu[n].stamp <= t_end) {
    sg += imu[n].gyro;
    sa += imu[n].acc;
    ++n;
  }
  if (static_cast<int>(n) < o.init_min_samples) {
    throw DataError("only " + std::to_string(n) + " IMU samples in the first " +
                    std::to_string(o.init_duration_s) + " s; static initialization needs " +
                    std::to_string(o.init_min_samples) + " (coarse.init_min_samples)");
  }
  r.samples = static_cast<int>(n);
  r.gyro_bias = sg / static_cast<double>(n);
  r.mean_acc = sa / static_cast<double>(n);
  double vg = 0, va = 0;
  for (size_t i = 0; i < n; ++i) {
    vg += (imu[i].gyro - r.gyro_bias).squaredNorm();
    va += (imu[i].acc - r.mean_acc).squaredNorm();
  }
  // Spread per axis (the sums run over three axes).
  r.gyro_std = std::sqrt(vg / (3.0 * static_cast<double>(n)));
  r.acc_std = std::sqrt(va / (3.0 * static_cast<double>(n)));
  if (r.gyro_std > o.init_max_gyro_std_radps || r.acc_std > o.init_max_acc_std_mps2) {
    throw DataError("the robot is not static during the first " +
                    std::to_string(o.init_duration_s) + " s of the IMU (gyro σ " +
                    std::to_string(r.gyro_std) + " rad/s, acc σ " + std::to_string(r.acc_std) +
                    " m/s^2; limits coarse.init_max_gyro_std_radps / init_max_acc_std_mps2)");
  }
  if (r.mean_acc.norm() < 5.0 || r.mean_acc.norm() > 15.0) {
    throw DataError("mean specific force at rest is " + std::to_string(r.mean_acc.norm()) +
                    " m/s^2, not ≈ 9.81 (accelerations must be in m/s^2)");
  }
  return r;
}

bool FitPlane(const std::vector<const MapPoint*>& pts, double max_residual, double max_flatness,
              Eigen::Vector3d* normal, double* d) {
  if (pts.size() < 3) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d view = Eigen::Vector3d::Zero();
  for (const MapPoint* p : pts) {
    c += p->p;
    view += p->view.cast<double>();
  }
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const MapPoint* p : pts) C += (p->p - c) * (p->p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  // Collinear neighbours do not define a plane.
  if (es.eigenvalues()(1) < 1e-8 * std::max(1.0, es.eigenvalues()(2))) return false;
  // Neighbours from two surfaces (room edges) fit a tilted plane within max_residual; their
  // smallest variance is large against the in-plane spread, clean patches have it ≈ noise.
  if (es.eigenvalues()(0) > max_flatness * es.eigenvalues()(1)) return false;
  // The side of the surface the neighbours were seen from (a surface is not seen from behind).
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(view) < 0) n = -n;
  const double dd = -n.dot(c);
  for (const MapPoint* p : pts) {
    if (std::abs(n.dot(p->p) + dd) > max_residual) return false;
  }
  *normal = n;
  *d = dd;
  return true;
}

void Ieskf::Propagate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc, double dt,
                      const CoarseOptions& o) {
  if (dt <= 0) return;
  const Eigen::Vector3d w = gyro - x_.bg;
  const Eigen::Vector3d a = acc - x_.ba;
  const Eigen::Vector3d a_map = x_.R * a + x_.g;
  // Error-state transition (FAST-LIO2 eq. 7, first order in dt).
  Matrix18d F = Matrix18d::Identity();
  F.block<3, 3>(0, 0) = ExpSO3(-w * dt);
  F.block<3, 3>(0, 9) = -Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(3, 6) = Eigen::Matrix3d::Identity() * dt;
  F.block<3, 3>(6, 0) = -x_.R * Skew(a) * dt;
  F.block<3, 3>(6, 12) = -x_.R * dt;
  F.block<3, 3>(6, 15) = Eigen::Matrix3d::Identity() * dt;
  Vector18d q = Vector18d::Zero();
  q.segment<3>(0).setConstant(o.gyro_noise_radps * o.gyro_noise_radps * dt * dt);
  q.segment<3>(6).setConstant(o.acc_noise_mps2 * o.acc_noise_mps2 * dt * dt);
  q.segment<3>(9).setConstant(o.gyro_bias_walk * o.gyro_bias_walk * dt);
  q.segment<3>(12).setConstant(o.acc_bias_walk * o.acc_bias_walk * dt);
  P_ = F * P_ * F.transpose();
  P_.diagonal() += q;
  // Mean (eq. 3): constant acceleration and angular rate over dt.
  x_.p += x_.v * dt + 0.5 * a_map * dt * dt;
  x_.v += a_map * dt;
  x_.R = x_.R * ExpSO3(w * dt);
}

UpdateStats Ieskf::Update(const std::vector<Eigen::Vector3d>& pts_imu,
                          const Eigen::Vector3d& sensor_imu, const VoxelMap& map,
                          const CoarseOptions& o, WorkerPool* pool) {
  UpdateStats st;
  const NavState prior = x_;
  const Matrix18d P_inv = P_.ldlt().solve(Matrix18d::Identity());
  const long n = static_cast<long>(pts_imu.size());
  std::vector<PlaneMatch> matches(pts_imu.size());
  const double w_lidar = 1.0 / (o.lidar_sigma_m * o.lidar_sigma_m);
  Matrix18d A = P_inv;
  bool converging = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::Matrix3d R = x_.R;
    const Eigen::Vector3d t = x_.p;
    const Eigen::Vector3d sensor = R * sensor_imu + t;
    // Neighbours and planes are searched again while the pose still moves; the last
    // iterations keep the planes and only re-evaluate the residuals (as FAST-LIO2 does).
    const bool search = it < o.research_iterations || !converging;
    // Correspondences: independent per point, so the result does not depend on the number of
    // threads; the sums below run serially in point order.
    auto match = [&](size_t begin, size_t end) {
      std::vector<const MapPoint*> nb;
      nb.reserve(static_cast<size_t>(o.knn) + 1);
      for (size_t i = begin; i < end; ++i) {
        PlaneMatch& m = matches[i];
        const Eigen::Vector3d& pb = pts_imu[i];
        const Eigen::Vector3d q = R * pb + t;
        if (search) {
          // The point must see the plane from the side its points were seen from: the two
          // faces of a wall are a wall thickness apart (15 cm in the demo building), within
          // the neighbour radius, and a room entered for the first time would otherwise lock
          // its walls onto the neighbouring room's faces of the same walls.
          m.has_plane =
              map.Nearest(q, o.knn, o.max_neighbor_dist_m, &nb) == o.knn &&
              FitPlane(nb, o.plane_max_residual_m, o.plane_max_flatness, &m.normal, &m.d) &&
              m.normal.dot(sensor - q) > 0;
        }
        m.valid = false;
        if (!m.has_plane) continue;
        m.residual = m.normal.dot(q) + m.d;
        // FAST-LIO2's gate: far points may have larger residuals (score 1 − 0.9|r|/√range).
        const double score = 1.0 - 0.9 * std::abs(m.residual) / std::sqrt(pb.norm());
        m.valid = score > 0.9 && std::abs(m.residual) <= o.outlier_residual_m;
      }
    };
    if (pool) {
      pool->For(pts_imu.size(), 128, match);
    } else {
      match(0, pts_imu.size());
    }
    Eigen::Matrix<double, 6, 6> HtH = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Htz = Eigen::Matrix<double, 6, 1>::Zero();
    int matched = 0;
    double sum_r2 = 0;
    for (long i = 0; i < n; ++i) {
      const PlaneMatch& m = matches[static_cast<size_t>(i)];
      if (!m.valid) continue;
      Eigen::Matrix<double, 1, 6> h;
      // ∂r/∂δθ = −nᵀ R [p]×, ∂r/∂δp = nᵀ (right perturbation of R).
      h.head<3>() = -m.normal.transpose() * R * Skew(pts_imu[static_cast<size_t>(i)]);
      h.tail<3>() = m.normal.transpose();
      HtH += h.transpose() * h;
      Htz += h.transpose() * m.residual;
      sum_r2 += m.residual * m.residual;
      ++matched;
    }
    st.matched = matched;
    st.rms_residual = matched > 0 ? std::sqrt(sum_r2 / matched) : 0.0;
    if (matched < o.min_matched_points) {
      // Too few planes (empty map, open space): keep the current iterate and covariance.
      st.iterations = it;
      return st;
    }
    // Degenerate directions (a corridor's axis): the planes' noise would inject spurious
    // information there, which the filter integrates into velocity. Keep the LiDAR's
    // information only along eigenvectors of HᵀH above the threshold (Zhang, Kaess & Singh,
    // "On degeneracy of optimization-based state estimation problems", ICRA 2016); the prior
    // (IMU propagation) carries the rest.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(HtH);
    const Eigen::Matrix<double, 6, 1> lambda = eig.eigenvalues();
    Eigen::Matrix<double, 6, 6> keep = Eigen::Matrix<double, 6, 6>::Zero();
    st.degenerate_dims = 0;
    for (int k = 0; k < 6; ++k) {
      if (lambda(k) >= o.degenerate_min_eigenvalue) {
        keep += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
      } else {
        ++st.degenerate_dims;
      }
    }
    if (st.degenerate_dims > 0) {
      HtH = keep * HtH * keep;
      Htz = keep * Htz;
    }
    st.min_eigenvalue = lambda(0);
    // Gauss-Newton step of the MAP cost ‖x ⊟ x̂‖²_P + Σ r²/σ² (FAST-LIO2 eq. 18).
    const Vector18d e = BoxMinus(x_, prior);
    A = P_inv;
    A.block<6, 6>(0, 0) += HtH * w_lidar;
    Vector18d b = -P_inv * e;
    b.head<6>() -= Htz * w_lidar;
    const Vector18d delta = A.ldlt().solve(b);
    x_ = BoxPlus(x_, delta);
    st.iterations = it + 1;
    converging = delta.head<3>().norm() < 10 * o.converge_rot_rad &&
                 delta.segment<3>(3).norm() < 10 * o.converge_trans_m;
    if (delta.head<3>().norm() < o.converge_rot_rad &&
        delta.segment<3>(3).norm() < o.converge_trans_m) {
      st.converged = true;
      break;
    }
  }
  // Posterior covariance (eq. 19): (Hᵀ R⁻¹ H + P⁻¹)⁻¹ at the last linearization.
  P_ = A.ldlt().solve(Matrix18d::Identity());
  P_ = 0.5 * (P_ + P_.transpose());
  return st;
}

}  // namespace hm::coarse
