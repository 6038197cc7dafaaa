#include "sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hm::sim {
namespace {

double PolyLength(const std::vector<Eigen::Vector2d>& p) {
  double L = 0;
  for (size_t i = 1; i < p.size(); ++i) L += (p[i] - p[i - 1]).norm();
  return L;
}

// The loop of a room, starting and ending at the point inset from its door.
std::vector<Eigen::Vector2d> RoomLoop(const Room& r, double inset) {
  const double wy = r.door_wall_y + r.inward * inset;
  const double fy = (r.inward > 0 ? r.y1 : r.y0) - r.inward * inset;
  const double xa = r.x0 + inset, xb = r.x1 - inset;
  return {{r.door_x, wy}, {xb, wy}, {xb, fy}, {xa, fy}, {xa, wy}, {r.door_x, wy}};
}

// Hermite cubic on [0, 1] with values a, b and slopes (already scaled by the interval) ma, mb.
double Hermite(double a, double b, double ma, double mb, double x) {
  const double x2 = x * x, x3 = x2 * x;
  return (2 * x3 - 3 * x2 + 1) * a + (x3 - 2 * x2 + x) * ma + (-2 * x3 + 3 * x2) * b +
         (x3 - x2) * mb;
}

}  // namespace

std::vector<Eigen::Vector2d> PlanPath(const Scene& scene, const RobotOptions& o) {
  std::vector<Eigen::Vector2d> p;
  const double in = o.loop_inset_m;
  if (scene.corridor_x1 <= scene.corridor_x0) {
    // One room: laps of the inset loop from the middle of its first side.
    const Room& r = scene.rooms.at(0);
    const double xa = r.x0 + in, xb = r.x1 - in, ya = r.y0 + in, yb = r.y1 - in;
    if (xb - xa < 1.0 || yb - ya < 1.0)
      throw std::invalid_argument("path: room too small for loop");
    p.emplace_back(0.5 * (xa + xb), ya);
    const Eigen::Vector2d lap[4] = {{xb, ya}, {xb, yb}, {xa, yb}, {xa, ya}};
    for (int k = 0; PolyLength(p) < o.path_length_m; ++k) p.push_back(lap[k % 4]);
    return p;
  }
  // Corridor and rooms: along the corridor's centre line, into each room in turn.
  const double yc = 0.5 * (scene.corridor_y0 + scene.corridor_y1);
  p.emplace_back(scene.corridor_x0 + 1.0, yc);
  std::vector<Room> rooms = scene.rooms;
  std::stable_sort(rooms.begin(), rooms.end(),
                   [](const Room& a, const Room& b) { return a.door_x < b.door_x; });
  for (const Room& r : rooms) {
    if (PolyLength(p) >= o.path_length_m) break;
    p.emplace_back(r.door_x, yc);
    for (const auto& q : RoomLoop(r, in)) p.push_back(q);
    p.emplace_back(r.door_x, yc);
  }
  if (PolyLength(p) < o.path_length_m) {
    throw std::invalid_argument("path: the building is too small for robot.path_length_m");
  }
  p.emplace_back(std::min(p.back().x() + 2.0, scene.corridor_x1 - 1.0), yc);
  return p;
}

Trajectory::Trajectory(const std::vector<Eigen::Vector2d>& polygon, const RobotOptions& o) {
  // Subdivide long edges so that the B-spline (which only approaches its control points)
  // follows straight edges exactly and cuts corners by a fraction of spacing_m.
  std::vector<Eigen::Vector2d> c;
  for (const auto& v : polygon) {
    if (!c.empty() && (v - c.back()).norm() < 1e-9) continue;
    if (!c.empty()) {
      const Eigen::Vector2d a = c.back();
      const int n = std::max(1, int(std::ceil((v - a).norm() / o.spacing_m)));
      for (int k = 1; k < n; ++k) c.push_back(a + (v - a) * double(k) / n);
    }
    c.push_back(v);
  }
  if (c.size() < 2) throw std::invalid_argument("trajectory: need at least 2 distinct points");
  // Mirrored end points: the curve starts at c[0] with zero curvature and a defined heading.
  q_.push_back(2 * c[0] - c[1]);
  q_.insert(q_.end(), c.begin(), c.end());
  q_.push_back(2 * c.back() - c[c.size() - 2]);
  const int segments = int(c.size()) - 1;
  // Arc length by Simpson's rule on a fine grid of U.
  const int per_seg = 64;
  const int N = segments * per_seg;
  table_u_.resize(N + 1);
  table_s_.resize(N + 1);
  auto speed_u = [&](double U) {
    Eigen::Vector2d p, d1, d2;
    Eval(U, &p, &d1, &d2);
    return d1.norm();
  };
  for (int i = 0; i <= N; ++i) {
    table_u_[i] = double(i) / per_seg;
    if (i > 0) {
      const double a = table_u_[i - 1], b = table_u_[i];
      table_s_[i] =
          table_s_[i - 1] + (b - a) / 6 * (speed_u(a) + 4 * speed_u(0.5 * (a + b)) + speed_u(b));
    }
  }
  length_ = table_s_.back();
  // Speed profile on an arc-length grid: curvature limit, then forward/backward passes for
  // the acceleration limit (v² grows by at most 2·a·ds per step).
  const double ds = 0.01;
  const int M = std::max(2, int(std::ceil(length_ / ds)));
  prof_s_.resize(M + 1);
  prof_v_.resize(M + 1);
  for (int i = 0; i <= M; ++i) {
    prof_s_[i] = length_ * i / M;
    Eigen::Vector2d p, d1, d2;
    Eval(UFromS(prof_s_[i]), &p, &d1, &d2);
    const double k = std::abs(d1.x() * d2.y() - d1.y() * d2.x()) / std::pow(d1.norm(), 3);
    prof_v_[i] = std::min(o.speed_m_s, k > 1e-9 ? std::sqrt(o.lateral_accel_m_s2 / k) : 1e9);
  }
  prof_v_[0] = prof_v_[M] = 0;
  const double step = length_ / M;
  for (int i = 1; i <= M; ++i) {
    prof_v_[i] =
        std::min(prof_v_[i], std::sqrt(prof_v_[i - 1] * prof_v_[i - 1] + 2 * o.accel_m_s2 * step));
  }
  for (int i = M - 1; i >= 0; --i) {
    prof_v_[i] =
        std::min(prof_v_[i], std::sqrt(prof_v_[i + 1] * prof_v_[i + 1] + 2 * o.accel_m_s2 * step));
  }
  prof_t_.assign(M + 1, 0.0);
  for (int i = 1; i <= M; ++i)
    prof_t_[i] = prof_t_[i - 1] + 2 * step / (prof_v_[i - 1] + prof_v_[i]);
  max_speed_ = *std::max_element(prof_v_.begin(), prof_v_.end());
  hold_ = o.hold_s;
  drive_ = prof_t_.back();
  duration_ = drive_ + 2 * hold_;
  map_from_building_ = BuildingFromBase(0).inverse();
}

void Trajectory::Eval(double U, Eigen::Vector2d* p, Eigen::Vector2d* d1,
                      Eigen::Vector2d* d2) const {
  const int segments = int(q_.size()) - 3;
  int i = std::clamp(int(std::floor(U)), 0, segments - 1);
  const double u = U - i, u2 = u * u, u3 = u2 * u;
  const Eigen::Vector2d &a = q_[i], &b = q_[i + 1], &c = q_[i + 2], &d = q_[i + 3];
  // Uniform cubic B-spline basis and its derivatives.
  *p = ((1 - u) * (1 - u) * (1 - u) * a + (3 * u3 - 6 * u2 + 4) * b +
        (-3 * u3 + 3 * u2 + 3 * u + 1) * c + u3 * d) /
       6;
  *d1 = (-(1 - u) * (1 - u) * a + (3 * u2 - 4 * u) * b + (-3 * u2 + 2 * u + 1) * c + u2 * d) / 2;
  *d2 = (1 - u) * a + (3 * u - 2) * b + (-3 * u + 1) * c + u * d;
}

double Trajectory::UFromS(double s) const {
  s = std::clamp(s, 0.0, length_);
  const auto it = std::upper_bound(table_s_.begin(), table_s_.end(), s);
  const size_t j = std::clamp<size_t>(it - table_s_.begin(), 1, table_s_.size() - 1);
  // Hermite in s with slopes dU/ds = 1/|r'(U)|, so that U(s) — and the robot's velocity — is
  // continuous across table nodes (IMU finite differences would otherwise see kinks).
  const double s0 = table_s_[j - 1], s1 = table_s_[j], h = s1 - s0;
  auto slope = [&](double U) {
    Eigen::Vector2d p, d1, d2;
    Eval(U, &p, &d1, &d2);
    return 1.0 / d1.norm();
  };
  return Hermite(table_u_[j - 1], table_u_[j], slope(table_u_[j - 1]) * h, slope(table_u_[j]) * h,
                 (s - s0) / h);
}

double Trajectory::SFromT(double t) const {
  t = std::clamp(t, 0.0, drive_);
  const auto it = std::upper_bound(prof_t_.begin(), prof_t_.end(), t);
  const size_t j = std::clamp<size_t>(it - prof_t_.begin(), 1, prof_t_.size() - 1);
  const double t0 = prof_t_[j - 1], h = prof_t_[j] - t0;
  return Hermite(prof_s_[j - 1], prof_s_[j], prof_v_[j - 1] * h, prof_v_[j] * h, (t - t0) / h);
}

Eigen::Isometry3d Trajectory::BuildingFromBase(double t) const {
  const double s = SFromT(t - hold_);
  Eigen::Vector2d p, d1, d2;
  Eval(UFromS(s), &p, &d1, &d2);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(std::atan2(d1.y(), d1.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x(), p.y(), 0.0);
  return T;
}

}  // namespace hm::sim
