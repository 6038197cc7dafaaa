// The fine pose graph in Ceres (docs/fine.md). Every pose is a 6-vector x = [ω; ρ] around a
// reference T₀, T = T₀ · Exp(x) with Exp(x) = (ExpSO3(ω), ρ): the same right perturbation in
// which AlignGicp returns its Hessian, so a GICP edge's information is used as it comes.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

#include "stages/common/geometry.h"
#include "stages/fine/fine.h"

namespace hm::fine {
namespace {

template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

template <typename T>
Mat3<T> ExpRot(const T* w) {
  Mat3<T> R;
  ceres::AngleAxisToRotationMatrix(w, ceres::ColumnMajorAdapter3x3(R.data()));
  return R;
}

template <typename T>
Vec3<T> LogRot(const Mat3<T>& R) {
  Vec3<T> w;
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R.data()), w.data());
  return w;
}

// T₀ · Exp(x) as (R, t).
template <typename T>
void Apply(const Eigen::Isometry3d& T0, const T* x, Mat3<T>* R, Vec3<T>* t) {
  const Mat3<T> R0 = T0.linear().cast<T>();
  *R = R0 * ExpRot(x);
  *t = T0.translation().cast<T>() + R0 * Vec3<T>(x[3], x[4], x[5]);
}

// e = Log(Z⁻¹ · A⁻¹ B) in the right-perturbation tangent, written into e[6].
template <typename T>
void RelativeError(const Mat3<T>& Ra, const Vec3<T>& ta, const Mat3<T>& Rb, const Vec3<T>& tb,
                   const Eigen::Isometry3d& Z, T* e) {
  const Mat3<T> Rz = Z.linear().cast<T>();
  const Mat3<T> Rab = Ra.transpose() * Rb;
  const Vec3<T> tab = Ra.transpose() * (tb - ta);
  const Vec3<T> w = LogRot<T>(Rz.transpose() * Rab);
  const Vec3<T> r = Rz.transpose() * (tab - Z.translation().cast<T>());
  for (int i = 0; i < 3; ++i) {
    e[i] = w[i];
    e[3 + i] = r[i];
  }
}

// sqrt of a PSD information matrix: U with UᵀU = I (negative eigenvalues from round-off are 0).
Eigen::Matrix<double, 6, 6> SqrtInformation(const Eigen::Matrix<double, 6, 6>& info) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (info + info.transpose()));
  const Eigen::Matrix<double, 6, 1> d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return d.asDiagonal() * es.eigenvectors().transpose();
}

// A GICP edge between two scans: r = U · Log(Z⁻¹ T_t⁻¹ T_s).
struct PairCost {
  Eigen::Isometry3d t0, s0, z;
  Eigen::Matrix<double, 6, 6> sqrt_info;
  template <typename T>
  bool operator()(const T* xt, const T* xs, T* res) const {
    Mat3<T> Rt, Rs;
    Vec3<T> tt, ts;
    Apply(t0, xt, &Rt, &tt);
    Apply(s0, xs, &Rs, &ts);
    T e[6];
    RelativeError(Rt, tt, Rs, ts, z, e);
    for (int i = 0; i < 6; ++i) {
      res[i] = T(0);
      for (int j = 0; j < 6; ++j) res[i] += T(sqrt_info(i, j)) * e[j];
    }
    return true;
  }
};

// A scan-to-coarse-map edge: the target is the map frame itself.
struct MapCost {
  Eigen::Isometry3d s0, z;
  Eigen::Matrix<double, 6, 6> sqrt_info;
  template <typename T>
  bool operator()(const T* xs, T* res) const {
    Mat3<T> Rs;
    Vec3<T> ts;
    Apply(s0, xs, &Rs, &ts);
    T e[6];
    RelativeError<T>(Mat3<T>::Identity(), Vec3<T>::Zero(), Rs, ts, z, e);
    for (int i = 0; i < 6; ++i) {
      res[i] = T(0);
      for (int j = 0; j < 6; ++j) res[i] += T(sqrt_info(i, j)) * e[j];
    }
    return true;
  }
};

// The gimbal: scan pose = station pose · base_from_lidar(encoder + correction), held by the
// mount's stiffness; the corrections are held by the encoder σ (separate residual).
struct KinematicCost {
  Eigen::Isometry3d b0, k0;
  Gimbal g;
  double pitch, yaw;  // encoder readings [rad]
  double w_rot, w_trans;
  template <typename T>
  bool operator()(const T* xb, const T* xk, const T* d, T* res) const {
    Mat3<T> Rb, Rk;
    Vec3<T> tb, tk;
    Apply(b0, xb, &Rb, &tb);
    Apply(k0, xk, &Rk, &tk);
    const T yaw_axis[3] = {T(0), T(0), T(yaw) + d[1]};
    const T pitch_axis[3] = {T(0), T(pitch) + d[0], T(0)};
    const Mat3<T> Ry = g.base_from_yaw.linear().cast<T>() * ExpRot(yaw_axis);
    const Vec3<T> ty = g.base_from_yaw.translation().cast<T>();
    const Mat3<T> Rp = Ry * g.yaw_from_pitch.linear().cast<T>() * ExpRot(pitch_axis);
    const Vec3<T> tp = ty + Ry * g.yaw_from_pitch.translation().cast<T>();
    const Mat3<T> Rl = Rp * g.pitch_from_lidar.linear().cast<T>();
    const Vec3<T> tl = tp + Rp * g.pitch_from_lidar.translation().cast<T>();
    const Mat3<T> Rpred = Rb * Rl;
    const Vec3<T> tpred = tb + Rb * tl;
    T e[6];
    RelativeError(Rpred, tpred, Rk, tk, Eigen::Isometry3d::Identity(), e);
    for (int i = 0; i < 3; ++i) {
      res[i] = T(w_rot) * e[i];
      res[3 + i] = T(w_trans) * e[3 + i];
    }
    return true;
  }
};

struct EncoderCost {
  double w;  // 1 / encoder σ [1/rad]
  template <typename T>
  bool operator()(const T* d, T* res) const {
    res[0] = T(w) * d[0];
    res[1] = T(w) * d[1];
    return true;
  }
};

// The standing robot is level (the IMU's gravity): base z axis along map z.
struct LevelCost {
  Eigen::Isometry3d b0;
  double w;  // 1 / σ [1/rad]
  template <typename T>
  bool operator()(const T* xb, T* res) const {
    Mat3<T> R;
    Vec3<T> t;
    Apply(b0, xb, &R, &t);
    res[0] = T(w) * R(0, 2);
    res[1] = T(w) * R(1, 2);
    return true;
  }
};

void Residual(const Edge& e, const std::vector<Eigen::Isometry3d>& poses, double* deg, double* m) {
  const Eigen::Isometry3d target =
      e.target < 0 ? Eigen::Isometry3d::Identity() : poses[static_cast<size_t>(e.target)];
  const Eigen::Isometry3d err =
      e.target_from_source.inverse() * target.inverse() * poses[static_cast<size_t>(e.source)];
  *deg = LogSO3(err.linear()).norm() / kDeg;
  *m = err.translation().norm();
}

}  // namespace

GraphResult SolveGraph(GraphInput* in, const Gimbal& g, const FineOptions& opt) {
  const size_t ns = in->scan_poses.size(), nb = in->station_poses.size();
  std::vector<std::array<double, 6>> xs(ns), xb(nb);
  std::vector<std::array<double, 2>> d(ns);
  for (auto& x : xs) x.fill(0.0);
  for (auto& x : xb) x.fill(0.0);
  for (auto& x : d) x.fill(0.0);
  ceres::Problem problem;
  for (Edge& e : *in->edges) {
    if (e.rejected) continue;
    const auto s = static_cast<size_t>(e.source);
    const Eigen::Matrix<double, 6, 6> u = SqrtInformation(e.information);
    if (e.target < 0) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MapCost, 6, 6>(
                                   new MapCost{in->scan_poses[s], e.target_from_source, u}),
                               nullptr, xs[s].data());
    } else {
      const auto t = static_cast<size_t>(e.target);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PairCost, 6, 6, 6>(new PairCost{
                                   in->scan_poses[t], in->scan_poses[s], e.target_from_source, u}),
                               nullptr, xs[t].data(), xs[s].data());
    }
  }
  const double deg = kDeg;
  for (size_t k = 0; k < ns; ++k) {
    const auto b = static_cast<size_t>(in->scan_station[k]);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<KinematicCost, 6, 6, 6, 2>(new KinematicCost{
            in->station_poses[b], in->scan_poses[k], g, in->pitch_rad[k], in->yaw_rad[k],
            1.0 / (opt.mount_sigma_deg * deg), 1.0 / opt.mount_sigma_m}),
        nullptr, xb[b].data(), xs[k].data(), d[k].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EncoderCost, 2, 2>(
                                 new EncoderCost{1.0 / (g.encoder_sigma_deg * deg)}),
                             nullptr, d[k].data());
  }
  for (size_t b = 0; b < nb; ++b) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LevelCost, 2, 6>(new LevelCost{
                                 in->station_poses[b], 1.0 / (opt.level_sigma_deg * deg)}),
                             nullptr, xb[b].data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.max_solver_iterations;
  so.num_threads = opt.gicp.num_threads;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  GraphResult r;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  auto update = [](Eigen::Isometry3d* T, const std::array<double, 6>& x) {
    *T = *T * MakeIsometry(Eigen::Vector3d(x[0], x[1], x[2]), Eigen::Vector3d(x[3], x[4], x[5]));
  };
  for (size_t k = 0; k < ns; ++k) update(&in->scan_poses[k], xs[k]);
  for (size_t b = 0; b < nb; ++b) update(&in->station_poses[b], xb[b]);
  for (size_t k = 0; k < ns; ++k) {
    r.pitch_rad.push_back(in->pitch_rad[k] + d[k][0]);
    r.yaw_rad.push_back(in->yaw_rad[k] + d[k][1]);
  }
  for (Edge& e : *in->edges) Residual(e, in->scan_poses, &e.residual_deg, &e.residual_m);
  return r;
}

}  // namespace hm::fine
