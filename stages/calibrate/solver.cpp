// The co-calibration solve in Ceres. Parameters: the rotation as an Eigen quaternion on
// ceres::EigenQuaternionManifold, t, (u0, v0), (c, d, e) and a0 … an. Residual per LiDAR edge
// point: r = 1 − f(Π(R P + t))/f_max with f the KDE grid of eq. (6)–(9) read by bicubic
// interpolation, so minimizing Σ ρ(r²) drives Π(P) onto dense camera edges.
#include "stages/calibrate/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stages/calibrate/solver_internal.h"
#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"

namespace hm::calibrate {
namespace {

using namespace internal;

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

namespace {

// One image of the solve: its edges, P moved into its LiDAR frame, its nearest-edge map.
struct ViewData {
  const EdgeSet* edges = nullptr;
  Eigen::Isometry3d lidar_from_ref = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> points;  // P in this view's lidar frame [m]
  EdgeDistance dist;
  std::vector<char> visible;
};

// Eq. (10) over every view: the distances of all views pooled, the largest share dropped.
double PooledProjectionError(const std::vector<ViewData>& views, const formats::Calibration& cal,
                             double trim, int* used) {
  std::vector<double> e;
  for (const auto& v : views) {
    const std::vector<double> d = EdgeDistances(v.dist, v.points, cal);
    e.insert(e.end(), d.begin(), d.end());
  }
  return TrimmedMean(std::move(e), trim, used);
}

// Adds one KDE residual per visible point of every view that projects into the ring.
int AddKdeResiduals(const std::vector<ViewData>& views, const std::vector<const Density*>& dens,
                    const formats::Calibration& cal, const SolveOptions& o, double alpha, Params* p,
                    ceres::Problem* problem) {
  const int nc = o.poly_degree + 1;
  int n = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    for (size_t i = 0; i < views[k].points.size(); ++i) {
      const Eigen::Vector3d& pt = views[k].points[i];
      Eigen::Vector2d uv;
      if (!views[k].visible[i] || !ProjectInRing(cal, pt, &uv)) continue;
      auto* cost = new ceres::DynamicAutoDiffCostFunction<KdeResidual, 8>(
          new KdeResidual{dens[k], pt, nc, alpha, o.kde_saturation});
      for (int s : {4, 3, 2, 2, nc}) cost->AddParameterBlock(s);
      cost->SetNumResiduals(1);
      problem->AddResidualBlock(cost, MakeLoss(o.robust_loss, o.robust_scale),
                                {p->q, p->t, p->centre, p->affine, p->a.data()});
      ++n;
    }
  }
  return n;
}

// Adds one point-to-edge residual per visible point whose nearest camera edge of its view lies
// within `gate` [px].
int AddEdgeResiduals(const std::vector<ViewData>& views, const formats::Calibration& cal,
                     const SolveOptions& o, double gate, double alpha, Params* p,
                     ceres::Problem* problem) {
  const int nc = o.poly_degree + 1;
  int n = 0;
  for (const auto& view : views) {
    const EdgeDistance& dist = view.dist;
    for (size_t i = 0; i < view.points.size(); ++i) {
      const Eigen::Vector3d& pt = view.points[i];
      Eigen::Vector2d uv;
      if (!view.visible[i] || !ProjectInRing(cal, pt, &uv)) continue;
      const int u = int(std::lround(uv[0])), v = int(std::lround(uv[1]));
      if (u < 0 || v < 0 || u >= dist.rows || v >= dist.cols) continue;
      const int k = dist.nearest[size_t(u) * dist.cols + v];
      if (k < 0) continue;
      const Eigen::Vector2d& q = view.edges->q[size_t(k)];
      const Eigen::Vector2d& nrm = view.edges->n[size_t(k)];
      if ((uv - q).norm() > gate || nrm.isZero()) continue;
      auto* cost = new ceres::DynamicAutoDiffCostFunction<EdgeResidual, 8>(
          new EdgeResidual{pt, q, nrm, nc, alpha});
      for (int s : {4, 3, 2, 2, nc}) cost->AddParameterBlock(s);
      cost->SetNumResiduals(1);
      problem->AddResidualBlock(cost, new ceres::HuberLoss(o.refine_huber_px),
                                {p->q, p->t, p->centre, p->affine, p->a.data()});
      ++n;
    }
  }
  return n;
}

// Parameters that ended on a bound: the data pushed them there (a weak direction or a guess
// farther off than the bounds allow); worth a look.
std::vector<std::string> AtBounds(const Params& p, const Params& p0, const SolveOptions& o) {
  std::vector<std::string> names;
  auto at = [&](const std::string& name, double v, double v0, double half) {
    if (half > 0 && std::abs(std::abs(v - v0) - half) <= 1e-9 * std::max(1.0, half)) {
      names.push_back(name);
    }
  };
  const char* tn[] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i) at(tn[i], p.t[i], p0.t[i], o.bound_translation_m);
  at("u0", p.centre[0], p0.centre[0], o.bound_centre_px);
  at("v0", p.centre[1], p0.centre[1], o.bound_centre_px);
  at("c", p.affine[0], p0.affine[0], o.bound_affine);
  at("d+e", p.affine[1], p0.affine[1], o.bound_affine);
  for (size_t i = 0; i < p.a.size(); ++i) {
    at("a" + std::to_string(i), p.a[i], p0.a[i], o.bound_a[i]);
  }
  return names;
}

}  // namespace

SolveResult Solve(const EdgeSet& camera_edges, const std::vector<Eigen::Vector3d>& points,
                  const formats::Calibration& initial, const SolveOptions& o, spdlog::logger* log,
                  const std::vector<Eigen::Vector3f>* cloud) {
  return Solve(std::vector<View>{{&camera_edges, Eigen::Isometry3d::Identity()}}, points, initial,
               o, log, cloud);
}

SolveResult Solve(const std::vector<View>& views_in, const std::vector<Eigen::Vector3d>& points,
                  const formats::Calibration& initial, const SolveOptions& o_ref,
                  spdlog::logger* log, const std::vector<Eigen::Vector3f>* cloud) {
  const SolveOptions o = ScaledToImage(o_ref, initial.image.rows);
  const Kernel kernel = KernelFromName(o.kernel);
  const int nc = o.poly_degree + 1;
  if (int(initial.intrinsics.a.size()) != nc || int(o.bound_a.size()) < nc) {
    throw std::invalid_argument("solve: intrinsics or bound_a do not match the degree");
  }
  if (views_in.empty()) throw std::invalid_argument("solve: no view");
  std::vector<ViewData> views(views_in.size());
  for (size_t k = 0; k < views.size(); ++k) {
    views[k].edges = views_in[k].edges;
    views[k].lidar_from_ref = views_in[k].lidar_from_ref;
    for (const auto& pt : points) views[k].points.push_back(views_in[k].lidar_from_ref * pt);
    views[k].dist = BuildEdgeDistance(*views_in[k].edges);
    views[k].visible.assign(points.size(), 1);
  }
  SolveResult res;
  res.calibration = initial;
  int used = 0;
  res.initial_projection_error_px = PooledProjectionError(views, initial, o.trim_fraction, &used);
  const Params p0(initial);
  Params p(initial);
  // The camera's view of the points at the current estimate (parallax hides some).
  auto update_visibility = [&] {
    if (!cloud || !(o.visibility_cell_deg > 0)) return;
    res.points_hidden = 0;
    for (auto& v : views) {
      v.visible =
          VisibleFromCamera(*cloud, points, res.calibration.camera_from_lidar * v.lidar_from_ref,
                            o.visibility_cell_deg, o.visibility_tolerance);
      res.points_hidden += int(std::count(v.visible.begin(), v.visible.end(), 0));
    }
  };
  for (size_t round = 0; round < o.bandwidths_px.size(); ++round) {
    const double h = o.bandwidths_px[round];
    RoundReport rep;
    rep.bandwidth_px = h;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<KdeGrid> grids;
    grids.reserve(views.size());  // Density keeps a reference: no reallocation
    std::vector<std::unique_ptr<Density>> density;
    std::vector<const Density*> dens;
    for (const auto& v : views) {
      grids.push_back(BuildKde(*v.edges, h, kernel, o.step_per_bandwidth));
      density.push_back(std::make_unique<Density>(grids.back()));
      dens.push_back(density.back().get());
    }
    rep.kde_s = Seconds(t0);
    rep.grid_step_px = grids.front().step;
    t0 = std::chrono::steady_clock::now();
    ceres::Problem problem;
    update_visibility();
    const int n_res = AddKdeResiduals(views, dens, res.calibration, o, p0.alpha, &p, &problem);
    if (n_res == 0) throw std::runtime_error("solve: no LiDAR edge point projects into the ring");
    problem.SetManifold(p.q, new ceres::EigenQuaternionManifold);
    const Eigen::Quaterniond q0(p0.q[3], p0.q[0], p0.q[1], p0.q[2]);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RotationBound, 1, 4>(new RotationBound{
            q0.inverse(), std::sin(0.5 * o.bound_rotation_deg * kDeg), 100.0 * n_res}),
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
    rep.projection_error_px = PooledProjectionError(views, res.calibration, o.trim_fraction, &used);
    const Eigen::Vector3d dr = LogSO3(res.calibration.camera_from_lidar.linear() *
                                      initial.camera_from_lidar.linear().transpose());
    if (log) {
      log->info(
          "round h={} px (grid step {} px): {} points in {} view(s) ({} hidden), cost {:.5f} -> "
          "{:.5f}, {} iterations, projection error {:.3f} px, rotation from the guess [{:.3f} "
          "{:.3f} {:.3f}] deg ({:.2f} s KDE, {:.2f} s solve)",
          h, grids.front().step, n_res, views.size(), res.points_hidden, rep.initial_cost,
          rep.final_cost, rep.iterations, rep.projection_error_px, dr.x() / kDeg, dr.y() / kDeg,
          dr.z() / kDeg, rep.kde_s, rep.solve_s);
    }
    res.rounds.push_back(rep);
  }
  bool can_refine = !o.bandwidths_px.empty();
  for (const auto& v : views) can_refine = can_refine && v.edges->n.size() == v.edges->q.size();
  for (int it = 0; it < o.refine_iterations && can_refine; ++it) {
    RoundReport rep;
    rep.bandwidth_px = 0;  // marks the point-to-edge refinement
    auto t0 = std::chrono::steady_clock::now();
    const double gate = o.refine_gate_bandwidths * o.bandwidths_px.back();
    ceres::Problem problem;
    update_visibility();
    const int n_res = AddEdgeResiduals(views, res.calibration, o, gate, p0.alpha, &p, &problem);
    if (n_res < 20) break;  // nothing left to refine against
    problem.SetManifold(p.q, new ceres::EigenQuaternionManifold);
    SetBounds(&problem, &p, p0, o);
    SolveRound(&problem, n_res, o.max_iterations, t0, &rep);
    p.To(&res.calibration);
    rep.projection_error_px = PooledProjectionError(views, res.calibration, o.trim_fraction, &used);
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
    if (rot / kDeg > 1.01 * o.bound_rotation_deg) {
      throw std::runtime_error("solve: the rotation moved " + std::to_string(rot / kDeg) +
                               " deg from the initial guess, beyond bound_rotation_deg");
    }
  }
  res.projection_error_px =
      res.rounds.empty() ? res.initial_projection_error_px : res.rounds.back().projection_error_px;
  res.points_used = used;
  for (const auto& v : views) {
    int n = 0;
    res.view_projection_error_px.push_back(
        TrimmedMean(EdgeDistances(v.dist, v.points, res.calibration), o.trim_fraction, &n));
  }
  res.at_bounds = AtBounds(p, p0, o);
  if (log && !res.at_bounds.empty()) {
    std::string names;
    for (const auto& n : res.at_bounds) names += (names.empty() ? "" : ", ") + n;
    log->warn("parameters on their bounds at the end: {}", names);
  }
  res.converged = !res.rounds.empty() && res.rounds.back().converged;
  return res;
}

}  // namespace hm::calibrate
