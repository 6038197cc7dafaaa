#include "stages/coarse/odometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "stages/common/geometry.h"

namespace hm::coarse {
namespace {

// Points within the range limits (finite), as indices into the frame.
std::vector<size_t> RangeFilter(const LidarFrame& f, const CoarseOptions& o) {
  std::vector<size_t> keep;
  keep.reserve(f.xyz.size());
  for (size_t i = 0; i < f.xyz.size(); ++i) {
    const double r = f.xyz[i].norm();
    if (std::isfinite(r) && r >= o.min_range_m && r <= o.max_range_m) keep.push_back(i);
  }
  return keep;
}

double FrameEnd(const LidarFrame& f) {
  float t_max = 0.0f;
  for (float t : f.t) t_max = std::max(t_max, t);
  return f.stamp + static_cast<double>(t_max);
}

// Exp of a small rotation vector (Rodrigues: R = I + a [w]x + b [w]x²). Undistortion runs
// once per point, and within an IMU interval the angle is ~1e-3 rad: Taylor coefficients
// there (truncation < 1e-15) spare the sin/cos and the axis normalization of the general form.
void ExpCoefficients(double th2, double* a, double* b) {
  if (th2 < 1e-4) {
    *a = 1.0 - th2 / 6.0 + th2 * th2 / 120.0;
    *b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
  } else {
    const double th = std::sqrt(th2);
    *a = std::sin(th) / th;
    *b = (1.0 - std::cos(th)) / th2;
  }
}

Eigen::Matrix3d ExpSmall(const Eigen::Vector3d& w) {
  double a, b;
  ExpCoefficients(w.squaredNorm(), &a, &b);
  const Eigen::Matrix3d W = Skew(w);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

// The motion sample in force at tau (the latest at or before it, or the first).
const MotionSample& SampleAt(const std::vector<MotionSample>& motion, double tau) {
  auto it = std::upper_bound(motion.begin(), motion.end(), tau,
                             [](double v, const MotionSample& s) { return v < s.t; });
  return it == motion.begin() ? motion.front() : *(it - 1);
}

}  // namespace

Eigen::Isometry3d PoseAt(const std::vector<MotionSample>& motion, double tau) {
  const MotionSample& s = SampleAt(motion, tau);
  const double dt = tau - s.t;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R * ExpSmall(s.w * dt);
  T.translation() = s.p + s.v * dt + 0.5 * s.a * dt * dt;
  return T;
}

std::vector<Eigen::Vector3d> Undistort(const std::vector<Eigen::Vector3d>& pts_lidar,
                                       const std::vector<double>& times,
                                       const std::vector<MotionSample>& motion,
                                       const Eigen::Isometry3d& imu_from_lidar,
                                       const Eigen::Isometry3d& map_from_imu_end,
                                       WorkerPool* pool) {
  std::vector<Eigen::Vector3d> out(pts_lidar.size());
  const Eigen::Isometry3d end_from_map = map_from_imu_end.inverse();
  auto body = [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      // PoseAt(motion, tau) * x, without forming the pose.
      const MotionSample& s = SampleAt(motion, times[k]);
      const double dt = times[k] - s.t;
      const Eigen::Vector3d x = imu_from_lidar * pts_lidar[k];
      const Eigen::Vector3d w = s.w * dt;
      double a, b;
      ExpCoefficients(w.squaredNorm(), &a, &b);
      const Eigen::Vector3d wx = w.cross(x);
      const Eigen::Vector3d y =
          s.R * (x + a * wx + b * w.cross(wx)) + s.p + s.v * dt + 0.5 * s.a * dt * dt;
      out[k] = end_from_map * y;
    }
  };
  if (pool) {
    pool->For(pts_lidar.size(), 2048, body);
  } else {
    body(0, pts_lidar.size());
  }
  return out;
}

Odometry::Odometry(const CoarseOptions& o, const Eigen::Isometry3d& base_from_lidar,
                   const Eigen::Isometry3d& lidar_from_imu, std::vector<formats::ImuSample> imu)
    : o_(o),
      use_imu_(o.mode == "lio"),
      base_from_imu_(base_from_lidar * lidar_from_imu),
      imu_from_lidar_(lidar_from_imu.inverse()),
      imu_(std::move(imu)),
      map_(o.map_voxel_m, o.map_max_points_per_voxel, o.map_min_spacing_m),
      pool_(o.num_threads) {
  if (use_imu_) init_ = StaticInit(imu_, o_);
}

Eigen::Isometry3d Odometry::MapFromImu() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = filter_.state().R;
  T.translation() = filter_.state().p;
  return T;
}

void Odometry::PropagateTo(double t_end, std::vector<MotionSample>* motion) {
  // Linear interpolation of the IMU reading at t (held beyond the ends).
  auto reading = [this](double t, size_t k, Eigen::Vector3d* g, Eigen::Vector3d* a) {
    if (k == 0 || k >= imu_.size()) {
      const auto& s = k == 0 ? imu_.front() : imu_.back();
      *g = s.gyro;
      *a = s.acc;
      return;
    }
    const auto& s0 = imu_[k - 1];
    const auto& s1 = imu_[k];
    const double u = std::clamp((t - s0.stamp) / std::max(1e-12, s1.stamp - s0.stamp), 0.0, 1.0);
    *g = (1 - u) * s0.gyro + u * s1.gyro;
    *a = (1 - u) * s0.acc + u * s1.acc;
  };
  // Holding the last reading for more than two IMU periods would be invention.
  const double period =
      imu_.size() > 1 ? (imu_.back().stamp - imu_.front().stamp) / (imu_.size() - 1) : 0.0;
  if (t_end > imu_.back().stamp + 2.0 * period) {
    throw DataError("the IMU ends at " + std::to_string(imu_.back().stamp) +
                    " s, before the LiDAR frame ending at " + std::to_string(t_end) + " s");
  }
  motion->clear();
  while (t_state_ < t_end) {
    while (imu_next_ < imu_.size() && imu_[imu_next_].stamp <= t_state_) ++imu_next_;
    if (imu_next_ > 0 && imu_next_ < imu_.size() &&
        imu_[imu_next_].stamp - imu_[imu_next_ - 1].stamp > o_.imu_max_gap_s) {
      throw DataError("gap of " +
                      std::to_string(imu_[imu_next_].stamp - imu_[imu_next_ - 1].stamp) +
                      " s in the IMU after " + std::to_string(imu_[imu_next_ - 1].stamp) +
                      " s (coarse.imu_max_gap_s " + std::to_string(o_.imu_max_gap_s) + ")");
    }
    const double t1 = imu_next_ < imu_.size() ? std::min(imu_[imu_next_].stamp, t_end) : t_end;
    Eigen::Vector3d g0, a0, g1, a1;
    reading(t_state_, imu_next_, &g0, &a0);
    reading(t1, imu_next_, &g1, &a1);
    const Eigen::Vector3d gm = 0.5 * (g0 + g1), am = 0.5 * (a0 + a1);
    const NavState& x = filter_.state();
    MotionSample s;
    s.t = t_state_;
    s.R = x.R;
    s.p = x.p;
    s.v = x.v;
    s.a = x.R * (am - x.ba) + x.g;
    s.w = gm - x.bg;
    motion->push_back(s);
    filter_.Propagate(gm, am, t1 - t_state_, o_);
    t_state_ = t1;
  }
  MotionSample last = motion->empty() ? MotionSample() : motion->back();
  last.t = t_state_;
  last.R = filter_.state().R;
  last.p = filter_.state().p;
  last.v = filter_.state().v;
  motion->push_back(last);
}

void Odometry::PredictConstantVelocity(double t_end, std::vector<MotionSample>* motion) {
  MotionSample s;
  if (!history_.empty()) {
    s.t = history_.back().first;
    s.R = history_.back().second.linear();
    s.p = history_.back().second.translation();
  } else {  // first frame: stay at the initial pose
    s.t = t_end;
    s.R = filter_.state().R;
    s.p = filter_.state().p;
  }
  if (history_.size() >= 2) {
    const auto& [t0, T0] = history_[history_.size() - 2];
    const auto& [t1, T1] = history_.back();
    const double dt = std::max(1e-6, t1 - t0);
    s.w = LogSO3(T0.linear().transpose() * T1.linear()) / dt;
    s.v = (T1.translation() - T0.translation()) / dt;
  }
  motion->assign(1, s);
  const Eigen::Isometry3d pred = PoseAt(*motion, t_end);
  NavState x;
  x.R = pred.linear();
  x.p = pred.translation();
  Matrix18d P = Matrix18d::Identity();
  P.diagonal().segment<3>(0).setConstant(o_.cv_sigma_rot_rad * o_.cv_sigma_rot_rad);
  P.diagonal().segment<3>(3).setConstant(o_.cv_sigma_pos_m * o_.cv_sigma_pos_m);
  filter_.Reset(x, P);
  t_state_ = t_end;
}

FrameResult Odometry::Process(const LidarFrame& f) {
  FrameResult r;
  const double t_end = FrameEnd(f);
  if (!started_) {
    NavState x;
    Matrix18d P = Matrix18d::Zero();
    Eigen::Isometry3d map_from_base = Eigen::Isometry3d::Identity();
    if (use_imu_) {
      // map: z against gravity, origin and heading of the base at the first frame.
      const Eigen::Vector3d down_base = base_from_imu_.linear() * (-init_.mean_acc.normalized());
      map_from_base.linear() =
          Eigen::Quaterniond::FromTwoVectors(down_base, -Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
      x.bg = init_.gyro_bias;
      x.g = -init_.mean_acc.norm() * Eigen::Vector3d::UnitZ();
    }
    const Eigen::Isometry3d map_from_imu = map_from_base * base_from_imu_;
    x.R = map_from_imu.linear();
    x.p = map_from_imu.translation();
    P.diagonal().segment<3>(0).setConstant(1e-6);  // the map frame is defined by this pose
    P.diagonal().segment<3>(3).setConstant(1e-6);
    P.diagonal().segment<3>(6).setConstant(1e-4);  // static start
    P.diagonal().segment<3>(9).setConstant(o_.init_gyro_bias_sigma * o_.init_gyro_bias_sigma);
    const double s2a = o_.init_acc_bias_sigma * o_.init_acc_bias_sigma;
    P.diagonal().segment<3>(12).setConstant(s2a);
    P.diagonal().segment<3>(15).setConstant(o_.init_gravity_sigma * o_.init_gravity_sigma);
    if (use_imu_) {
      // At rest the specific force is f = −Rᵀg + b_a: the alignment fixed R from f, so an
      // accelerometer bias error δb_a is a gravity error δg = R δb_a in this frame (the tilt
      // |b_a,xy| / g that a static start cannot see). Correlating them lets the filter move
      // gravity when turns make the bias observable; the map keeps the frame it was built in.
      P.block<3, 3>(15, 15) += s2a * Eigen::Matrix3d::Identity();
      P.block<3, 3>(15, 12) = s2a * x.R;
      P.block<3, 3>(12, 15) = s2a * x.R.transpose();
    }
    filter_.Reset(x, P);
    t_state_ = std::min(f.stamp, t_end);
    started_ = true;
  }
  std::vector<MotionSample> motion;
  if (use_imu_) {
    PropagateTo(t_end, &motion);
  } else {
    PredictConstantVelocity(t_end, &motion);
  }
  const std::vector<size_t> keep = RangeFilter(f, o_);
  std::vector<Eigen::Vector3d> pts(keep.size());
  std::vector<double> times(keep.size());
  r.intensity.resize(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) {
    pts[i] = f.xyz[keep[i]];
    times[i] = f.stamp + static_cast<double>(f.t[keep[i]]);
    r.intensity[i] = f.intensity.empty() ? 0.0f : f.intensity[keep[i]];
  }
  const std::vector<Eigen::Vector3d> body =
      Undistort(pts, times, motion, imu_from_lidar_, MapFromImu(), &pool_);
  std::vector<Eigen::Vector3d> sparse;
  for (size_t i : VoxelDownsample(body, o_.scan_voxel_m)) sparse.push_back(body[i]);
  r.points_in = static_cast<int>(body.size());
  r.points_used = static_cast<int>(sparse.size());
  if (!map_.empty() && !sparse.empty()) {
    const UpdateStats st = filter_.Update(sparse, imu_from_lidar_.translation(), map_, o_, &pool_);
    r.matched = st.matched;
    r.iterations = st.iterations;
    r.converged = st.converged;
    r.rms_residual_m = st.rms_residual;
    r.degenerate_dims = st.degenerate_dims;
    r.min_eigenvalue = st.min_eigenvalue;
  }
  const Eigen::Isometry3d map_from_imu = MapFromImu();
  r.map_points.resize(body.size());
  for (size_t i = 0; i < body.size(); ++i) r.map_points[i] = map_from_imu * body[i];
  // Every registered point is offered to the map; the voxel capacity and the min spacing
  // bound its density (FAST-LIO2 adds the downsampled scan only, which leaves the map too
  // sparse for plane fits during the first frames of a sparse Mid-360 run).
  map_.Insert(r.map_points, map_from_imu * imu_from_lidar_.translation());
  map_.RemoveFar(map_from_imu.translation(), o_.map_max_distance_m);
  history_.emplace_back(t_end, map_from_imu);
  if (history_.size() > 2) history_.erase(history_.begin());
  r.stamp = t_end;
  r.map_from_base = map_from_imu * base_from_imu_.inverse();
  return r;
}

FrameResult MapWithTrajectory(const LidarFrame& f, const CoarseOptions& o,
                              const Eigen::Isometry3d& base_from_lidar,
                              const std::function<Eigen::Isometry3d(double)>& map_from_base) {
  FrameResult r;
  const std::vector<size_t> keep = RangeFilter(f, o);
  r.map_points.resize(keep.size());
  r.intensity.resize(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) {
    const double tau = f.stamp + static_cast<double>(f.t[keep[i]]);
    r.map_points[i] = map_from_base(tau) * (base_from_lidar * f.xyz[keep[i]]);
    r.intensity[i] = f.intensity.empty() ? 0.0f : f.intensity[keep[i]];
  }
  r.points_in = static_cast<int>(keep.size());
  r.stamp = FrameEnd(f);
  r.map_from_base = map_from_base(r.stamp);
  return r;
}

}  // namespace hm::coarse
