#include "stages/plan/planner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages/common/geometry.h"

namespace hm::plan {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

PlanResult Plan(const PlanInput& in, const PlannerOptions& opt,
                const std::function<void(const std::string&)>& progress) {
  if (in.trajectory.empty()) throw std::invalid_argument("plan: empty trajectory");
  PlanResult r;
  OccupancyOptions oo = opt.occupancy;
  oo.margin_m = opt.floor.footprint_radius_m + oo.voxel_m;  // room for a footprint at the edge
  r.grid = BuildOccupancy(in.points, in.origins, oo);
  progress("occupancy: " + std::to_string(r.grid.Count(Voxel::kOccupied)) + " occupied, " +
           std::to_string(r.grid.Count(Voxel::kFree)) + " free voxels of " +
           std::to_string(opt.occupancy.voxel_m) + " m");
  FloorOptions fo = opt.floor;
  std::vector<double> zs;
  for (const auto& p : in.trajectory) zs.push_back(p.z());
  fo.floor_z_m = Median(zs);  // the base origin stands on the floor
  r.floor = BuildFloor(r.grid, in.trajectory, fo);
  const long reach = std::count(r.floor.reachable.begin(), r.floor.reachable.end(), 1);
  progress("floor at z = " + std::to_string(fo.floor_z_m) +
           " m: " + std::to_string(r.floor.blocked_columns) + " blocked, " +
           std::to_string(r.floor.seen_columns) + " seen-free columns, " +
           std::to_string(r.floor.traversable_cells) + " traversable cells, " +
           std::to_string(reach) + " reachable from " + std::to_string(r.floor.seeds) +
           " trajectory cells");
  if (reach == 0) throw std::invalid_argument("plan: no reachable floor under the trajectory");
  r.samples = SampleSurface(in.points, in.origins, in.roi, opt.surface);
  progress("ROI surface: " + std::to_string(r.samples.size()) + " samples");
  if (r.samples.empty()) throw std::invalid_argument("plan: no coarse-map surface in the ROI");
  // Candidates: reachable cells on a lattice, near the ROI.
  const int k = std::max(1, int(std::lround(opt.candidate_spacing_m / r.floor.cell_m)));
  r.candidate_spacing_m = k * r.floor.cell_m;
  for (int iy = 0; iy < r.floor.ny; iy += k) {
    for (int ix = 0; ix < r.floor.nx; ix += k) {
      const int c = r.floor.Id(ix, iy);
      if (!r.floor.reachable[size_t(c)] || !r.floor.traversable[size_t(c)]) continue;
      const Eigen::Vector2d xy = r.floor.CenterOf(c);
      if (DistanceToPolygon(in.roi.polygon, xy) > opt.candidate_margin_m) continue;
      r.candidates.emplace_back(xy.x(), xy.y(), fo.floor_z_m);
      r.candidate_cells.emplace_back(ix / k, iy / k);
    }
  }
  progress("candidates: " + std::to_string(r.candidates.size()) + " on a " +
           std::to_string(k * r.floor.cell_m) + " m lattice");
  if (r.candidates.empty()) throw std::invalid_argument("plan: no reachable floor near the ROI");
  std::vector<Eigen::Vector3d> sensors;
  for (const auto& c : r.candidates) {
    sensors.push_back(c + Eigen::Vector3d(0, 0, in.scan_centre_height_m));
  }
  r.visibility = ComputeVisibility(opt.scanner, r.grid, sensors, r.samples);
  const int n = int(r.samples.size());
  std::vector<int> all(r.candidates.size());
  for (size_t c = 0; c < all.size(); ++c) all[c] = int(c);
  r.coverable = CoveredCount(r.visibility, all, n);
  progress("visibility: " + std::to_string(r.coverable) + " of " + std::to_string(n) +
           " samples coverable from some candidate");
  r.selection = SelectViewpoints(r.visibility, n, opt.selection);
  std::vector<Eigen::Vector2d> stops;
  for (int c : r.selection.chosen) stops.push_back(r.candidates[size_t(c)].head<2>());
  r.start = in.trajectory.back();
  // The run may end off the lattice's reachable cells; start from the nearest reachable one.
  Eigen::Vector2d start_xy = r.start.head<2>();
  if (!r.floor.Reachable(start_xy)) {
    double best = 1e300;
    for (size_t c = 0; c < r.floor.reachable.size(); ++c) {
      if (!r.floor.reachable[c]) continue;
      const double d = (r.floor.CenterOf(int(c)) - r.start.head<2>()).norm();
      if (d < best) best = d, start_xy = r.floor.CenterOf(int(c));
    }
  }
  r.route = PlanRoute(r.floor, start_xy, stops);
  // Viewpoints in driving order.
  r.times_covered.assign(size_t(n), 0);
  int covered = 0;
  for (size_t i = 0; i < r.route.order.size(); ++i) {
    PlannedViewpoint v;
    v.candidate = r.selection.chosen[size_t(r.route.order[i])];
    v.base = r.candidates[size_t(v.candidate)];
    const auto& leg = r.route.legs[i];
    if (leg.size() >= 2) {
      const Eigen::Vector2d d = leg.back() - leg[leg.size() - std::min<size_t>(leg.size(), 4)];
      v.yaw_deg = std::atan2(d.y(), d.x()) / kDeg;
    }
    const auto& vis = r.visibility[size_t(v.candidate)];
    v.covered = int(vis.size());
    for (int s : vis) v.gain += r.times_covered[size_t(s)]++ == 0;
    covered += v.gain;
    v.cumulative = double(covered) / n;
    if (i > 0) {
      v.overlap_prev = Overlap(r.visibility[size_t(r.viewpoints.back().candidate)], vis);
    }
    v.leg_m = r.route.leg_m[i];
    r.viewpoints.push_back(v);
  }
  r.coverage = double(covered) / n;
  progress("selection: " + std::to_string(r.viewpoints.size()) + " viewpoints cover " +
           std::to_string(100.0 * r.coverage) + " % of the samples; route " +
           std::to_string(r.route.length_m) + " m");
  // Baseline: the coarsest uniform grid that reaches the plan's coverage.
  for (int step = 1; step <= opt.max_grid_step; ++step) {
    GridPlan g = UniformGrid(r.visibility, r.candidate_cells, step, n);
    if (g.covered < covered) continue;
    if (!r.grid_reached || g.chosen.size() < r.grid_baseline.chosen.size()) {
      r.grid_baseline = g;
      r.grid_reached = true;
    }
  }
  return r;
}

}  // namespace hm::plan
