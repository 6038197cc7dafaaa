// The co-calibration solve in Ceres. Parameters: the rotation as an Eigen quaternion on
// ceres::EigenQuaternionManifold, t, (u0, v0), (c, d, e) and a0 … an. Residual per LiDAR edge
// point: r = 1 − f(Π(R P + t))/f_max with f the KDE grid of eq. (6)–(9) read by bicubic
// interpolation, so minimizing Σ ρ(r²) drives Π(P) onto dense camera edges.
#include "stages/calibrate/solver.h"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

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
    const Eigen::Map<const Eigen::Quaternion<T>> q(x[0]);
    const Eigen::Matrix<T, 3, 1> pc =
        q * p.cast<T>() + Eigen::Map<const Eigen::Matrix<T, 3, 1>>(x[1]);
    T u, v;
    const T d = x[3][1] - T(alpha), e = x[3][1] + T(alpha);
    if (!ProjectRing(pc.data(), x[2][0], x[2][1], x[3][0], d, e, x[4], n_coeffs, &u, &v)) {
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
    const Eigen::Map<const Eigen::Quaternion<T>> qr(x[0]);
    const Eigen::Matrix<T, 3, 1> pc =
        qr * p.cast<T>() + Eigen::Map<const Eigen::Matrix<T, 3, 1>>(x[1]);
    T u, v;
    const T d = x[3][1] - T(alpha), e = x[3][1] + T(alpha);
    if (!ProjectRing(pc.data(), x[2][0], x[2][1], x[3][0], d, e, x[4], n_coeffs, &u, &v)) {
      r[0] = T(0);
      return true;
    }
    r[0] = T(n[0]) * (u - T(q[0])) + T(n[1]) * (v - T(q[1]));
    return true;
  }
};

// The rotation bound as a one-sided penalty on the quaternion: zero while angle(R, R⁰) ≤ the
// bound, growing linearly in sin(angle/2) beyond it (a quaternion has no box bounds).
struct RotationBound {
  Eigen::Quaterniond q0_inverse;
  double sin_half_bound;
  double weight;

  template <typename T>
  bool operator()(const T* q, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qq(q);
    const Eigen::Quaternion<T> d = qq * q0_inverse.cast<T>();
    const T s = d.vec().norm();
    r[0] = s > T(sin_half_bound) ? T(weight) * (s - T(sin_half_bound)) : T(0);
    return true;
  }
};

ceres::LossFunction* MakeLoss(const std::string& name, double scale) {
  if (name == "cauchy") return new ceres::CauchyLoss(scale);
  if (name == "huber") return new ceres::HuberLoss(scale);
  if (name == "none") return nullptr;
  throw std::invalid_argument("unknown robust loss '" + name + "' (cauchy | huber | none)");
}

bool ProjectInRing(const formats::Calibration& cal, const Eigen::Vector3d& p, Eigen::Vector2d* uv) {
  const RingCamera cam(cal.intrinsics);
  return cam.Project(cal.camera_from_lidar * p, uv) && InRing(cal.image, cal.intrinsics, *uv);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Levenberg–Marquardt (Ceres' trust-region default) on one round's problem; the round's solve
// figures, costs per residual, go into `rep` (solve time counted from t0).
void SolveRound(ceres::Problem* problem, int n_res, int max_iterations,
                std::chrono::steady_clock::time_point t0, RoundReport* rep) {
  ceres::Solver::Options sopts;
  sopts.minimizer_type = ceres::TRUST_REGION;
  sopts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  sopts.linear_solver_type = ceres::DENSE_QR;
  sopts.max_num_iterations = max_iterations;
  sopts.num_threads = 2;
  sopts.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(sopts, problem, &summary);
  rep->solve_s = Seconds(t0);
  rep->initial_cost = summary.initial_cost / n_res;
  rep->final_cost = summary.final_cost / n_res;
  rep->iterations = int(summary.iterations.size()) - 1;
  rep->converged = summary.termination_type == ceres::CONVERGENCE;
  rep->termination = summary.message;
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

void Bound(ceres::Problem* pb, double* block, int i, double centre, double half) {
  pb->SetParameterLowerBound(block, i, centre - half);
  pb->SetParameterUpperBound(block, i, centre + half);
}

// Bounds about the initial guess (the seed's defaults, configs/defaults.yaml).
void SetBounds(ceres::Problem* pb, Params* p, const Params& p0, const SolveOptions& o) {
  for (int i = 0; i < 3; ++i) Bound(pb, p->t, i, p0.t[i], o.bound_translation_m);
  for (int i = 0; i < 2; ++i) Bound(pb, p->centre, i, p0.centre[i], o.bound_centre_px);
  for (int i = 0; i < 2; ++i) Bound(pb, p->affine, i, p0.affine[i], o.bound_affine);
  for (size_t i = 0; i < p->a.size(); ++i) Bound(pb, p->a.data(), int(i), p0.a[i], o.bound_a[i]);
}

}  // namespace

SolveResult Solve(const EdgeSet& camera_edges, const std::vector<Eigen::Vector3d>& points,
                  const formats::Calibration& initial, const SolveOptions& o, spdlog::logger* log) {
  const int nc = o.poly_degree + 1;
  if (int(initial.intrinsics.a.size()) != nc || int(o.bound_a.size()) < nc) {
    throw std::invalid_argument("solve: intrinsics or bound_a do not match the degree");
  }
  SolveResult res;
  res.calibration = initial;
  const EdgeDistance dist = BuildEdgeDistance(camera_edges);
  int used = 0;
  res.initial_projection_error_px = ProjectionError(dist, points, initial, o.trim_fraction, &used);
  const Params p0(initial);
  Params p(initial);
  for (size_t round = 0; round < o.bandwidths_px.size(); ++round) {
    const double h = o.bandwidths_px[round];
    RoundReport rep;
    rep.bandwidth_px = h;
    auto t0 = std::chrono::steady_clock::now();
    const KdeGrid grid = BuildKde(camera_edges, h, o.kernel, o.step_per_bandwidth);
    rep.kde_s = Seconds(t0);
    rep.grid_step_px = grid.step;
    const Density density(grid);
    t0 = std::chrono::steady_clock::now();
    ceres::Problem::Options popts;
    ceres::Problem problem(popts);
    int n_res = 0;
    for (const auto& pt : points) {
      Eigen::Vector2d uv;
      if (!ProjectInRing(res.calibration, pt, &uv)) continue;
      auto* cost = new ceres::DynamicAutoDiffCostFunction<KdeResidual, 8>(
          new KdeResidual{&density, pt, nc, p0.alpha, o.kde_saturation});
      for (int s : {4, 3, 2, 2, nc}) cost->AddParameterBlock(s);
      cost->SetNumResiduals(1);
      problem.AddResidualBlock(cost, MakeLoss(o.robust_loss, o.robust_scale),
                               {p.q, p.t, p.centre, p.affine, p.a.data()});
      ++n_res;
    }
    if (n_res == 0) throw std::runtime_error("solve: no LiDAR edge point projects into the ring");
    problem.SetManifold(p.q, new ceres::EigenQuaternionManifold);
    const Eigen::Quaterniond q0(p0.q[3], p0.q[0], p0.q[1], p0.q[2]);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RotationBound, 1, 4>(new RotationBound{
            q0.inverse(), std::sin(0.5 * o.bound_rotation_deg * M_PI / 180), 100.0 * n_res}),
        nullptr, p.q);
    if (int(round) < o.intrinsics_from_round) {
      // Wide kernels see only the coarse layout: the extrinsic and the centre first (a centre
      // held off would be absorbed by a tilt of ~Δ/r'(θ)), r(θ) and the affine once the kernel
      // is narrow enough to resolve them.
      for (double* b : {p.affine, p.a.data()}) problem.SetParameterBlockConstant(b);
    }
    SetBounds(&problem, &p, p0, o);
    SolveRound(&problem, n_res, o.max_iterations, t0, &rep);
    p.To(&res.calibration);
    rep.projection_error_px =
        ProjectionError(dist, points, res.calibration, o.trim_fraction, &used);
    const Eigen::Vector3d dr = LogSO3(res.calibration.camera_from_lidar.linear() *
                                      initial.camera_from_lidar.linear().transpose());
    if (log) {
      log->info(
          "round h={} px (grid step {} px): {} points, cost {:.5f} -> {:.5f}, {} "
          "iterations, projection error {:.3f} px, rotation from the guess [{:.3f} {:.3f} "
          "{:.3f}] deg ({:.2f} s KDE, {:.2f} s solve)",
          h, grid.step, n_res, rep.initial_cost, rep.final_cost, rep.iterations,
          rep.projection_error_px, dr.x() * 180 / M_PI, dr.y() * 180 / M_PI, dr.z() * 180 / M_PI,
          rep.kde_s, rep.solve_s);
    }
    res.rounds.push_back(rep);
  }
  const bool can_refine =
      camera_edges.n.size() == camera_edges.q.size() && !o.bandwidths_px.empty();
  for (int it = 0; it < o.refine_iterations && can_refine; ++it) {
    RoundReport rep;
    rep.bandwidth_px = 0;  // marks the point-to-edge refinement
    auto t0 = std::chrono::steady_clock::now();
    const double gate = o.refine_gate_bandwidths * o.bandwidths_px.back();
    ceres::Problem problem;
    int n_res = 0;
    for (const auto& pt : points) {
      Eigen::Vector2d uv;
      if (!ProjectInRing(res.calibration, pt, &uv)) continue;
      const int u = int(std::lround(uv[0])), v = int(std::lround(uv[1]));
      if (u < 0 || v < 0 || u >= dist.rows || v >= dist.cols) continue;
      const int k = dist.nearest[size_t(u) * dist.cols + v];
      if (k < 0) continue;
      const Eigen::Vector2d& q = camera_edges.q[size_t(k)];
      const Eigen::Vector2d& n = camera_edges.n[size_t(k)];
      if ((uv - q).norm() > gate || n.isZero()) continue;
      auto* cost = new ceres::DynamicAutoDiffCostFunction<EdgeResidual, 8>(
          new EdgeResidual{pt, q, n, nc, p0.alpha});
      for (int s : {4, 3, 2, 2, nc}) cost->AddParameterBlock(s);
      cost->SetNumResiduals(1);
      problem.AddResidualBlock(cost, new ceres::HuberLoss(o.refine_huber_px),
                               {p.q, p.t, p.centre, p.affine, p.a.data()});
      ++n_res;
    }
    if (n_res < 20) break;  // nothing left to refine against
    problem.SetManifold(p.q, new ceres::EigenQuaternionManifold);
    SetBounds(&problem, &p, p0, o);
    SolveRound(&problem, n_res, o.max_iterations, t0, &rep);
    p.To(&res.calibration);
    rep.projection_error_px =
        ProjectionError(dist, points, res.calibration, o.trim_fraction, &used);
    if (log) {
      log->info(
          "point-to-edge refinement {} (gate {:.2f} px): {} pairs, cost {:.4f} -> {:.4f} px², {} "
          "iterations, projection error {:.3f} px ({:.2f} s)",
          it + 1, gate, n_res, rep.initial_cost, rep.final_cost, rep.iterations,
          rep.projection_error_px, rep.solve_s);
    }
    res.rounds.push_back(rep);
  }
  {
    // The penalty keeps R within the bound up to a sliver; beyond 1 % more the solve failed.
    const double rot = RotationAngle(res.calibration.camera_from_lidar, initial.camera_from_lidar);
    if (rot * 180 / M_PI > 1.01 * o.bound_rotation_deg) {
      throw std::runtime_error("solve: the rotation moved " + std::to_string(rot * 180 / M_PI) +
                               " deg from the initial guess, beyond bound_rotation_deg");
    }
  }
  res.projection_error_px =
      res.rounds.empty() ? res.initial_projection_error_px : res.rounds.back().projection_error_px;
  res.points_used = used;
  // Parameters that ended on a bound: the data pushed them there (a weak direction or a guess
  // farther off than the bounds allow); worth a look.
  auto at = [&](const char* name, double v, double v0, double half) {
    if (half > 0 && std::abs(std::abs(v - v0) - half) <= 1e-9 * std::max(1.0, half)) {
      res.at_bounds.push_back(name);
    }
  };
  const char* tn[] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i) at(tn[i], p.t[i], p0.t[i], o.bound_translation_m);
  at("u0", p.centre[0], p0.centre[0], o.bound_centre_px);
  at("v0", p.centre[1], p0.centre[1], o.bound_centre_px);
  at("c", p.affine[0], p0.affine[0], o.bound_affine);
  at("d+e", p.affine[1], p0.affine[1], o.bound_affine);
  for (int i = 0; i < nc; ++i) {
    at(("a" + std::to_string(i)).c_str(), p.a[size_t(i)], p0.a[size_t(i)], o.bound_a[size_t(i)]);
  }
  if (log && !res.at_bounds.empty()) {
    std::string names;
    for (const auto& n : res.at_bounds) names += (names.empty() ? "" : ", ") + n;
    log->warn("parameters on their bounds at the end: {}", names);
  }
  res.converged = !res.rounds.empty() && res.rounds.back().converged;
  return res;
}

double MeanCost(const KdeGrid& grid, const std::vector<Eigen::Vector3d>& points,
                const formats::Calibration& cal, const std::string& robust_loss,
                double robust_scale, double saturation) {
  const Density density(grid);
  std::unique_ptr<ceres::LossFunction> loss(MakeLoss(robust_loss, robust_scale));
  const Params p(cal);
  const double* x[5] = {p.q, p.t, p.centre, p.affine, p.a.data()};
  double sum = 0;
  for (const auto& pt : points) {
    double r = 1;
    Eigen::Vector2d uv;
    if (ProjectInRing(cal, pt, &uv))
      KdeResidual{&density, pt, int(p.a.size()), p.alpha, saturation}(x, &r);
    double rho[3] = {r * r, 1, 0};
    if (loss) loss->Evaluate(r * r, rho);
    sum += rho[0];
  }
  return points.empty() ? 0 : sum / double(points.size());
}

std::vector<CostCurve> CostCurves(const KdeGrid& grid, const std::vector<Eigen::Vector3d>& points,
                                  const formats::Calibration& cal, const SolveOptions& o, int steps,
                                  double rotation_deg, double translation_m) {
  std::vector<CostCurve> curves;
  const char* names[] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  for (int k = 0; k < 6; ++k) {
    CostCurve c;
    c.parameter = names[k];
    c.unit = k < 3 ? "deg" : "m";
    const double span = k < 3 ? rotation_deg : translation_m;
    for (int i = 0; i < steps; ++i) {
      const double off = steps > 1 ? -span + 2 * span * i / (steps - 1) : 0;
      formats::Calibration x = cal;
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      if (k < 3) {
        e[k] = off * M_PI / 180;
        x.camera_from_lidar.linear() = ExpSO3(e) * cal.camera_from_lidar.linear();
      } else {
        e[k - 3] = off;
        x.camera_from_lidar.translation() += e;
      }
      c.offsets.push_back(off);
      c.costs.push_back(MeanCost(grid, points, x, o.robust_loss, o.robust_scale, o.kde_saturation));
    }
    curves.push_back(std::move(c));
  }
  return curves;
}

formats::Calibration CanonicalGauge(const formats::Calibration& c) {
  formats::Calibration out = c;
  const double alpha = 0.5 * (c.intrinsics.e - c.intrinsics.d);
  out.camera_from_lidar =
      Eigen::Isometry3d(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ())) * c.camera_from_lidar;
  out.intrinsics.d = out.intrinsics.e = 0.5 * (c.intrinsics.d + c.intrinsics.e);
  return out;
}

double IntrinsicsDifferencePx(const formats::Calibration& a, const formats::RingIntrinsics& b,
                              int stride) {
  const RingCamera ca(a.intrinsics), cb(b);
  double worst = 0;
  for (int u = 0; u < a.image.rows; u += stride) {
    for (int v = 0; v < a.image.cols; v += stride) {
      const Eigen::Vector2d uv(u, v);
      if (!InRing(a.image, a.intrinsics, uv)) continue;
      Eigen::Vector3d ray;
      Eigen::Vector2d uv2;
      if (!ca.Unproject(uv, &ray) || !cb.Project(ray, &uv2)) return INFINITY;
      worst = std::max(worst, (uv2 - uv).norm());
    }
  }
  return worst;
}

}  // namespace hm::calibrate
