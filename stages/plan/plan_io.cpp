#include "stages/plan/plan_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "formats/error.h"
#include "formats/ply.h"
#include "formats/session.h"
#include "formats/tum.h"
#include "formats/yaml_util.h"
#include "stages/common/geometry.h"

namespace hm::plan {

PlanInput ReadInputs(const PlanOptions& opt, RunContext& ctx) {
  PlanInput in;
  const std::string session_path = ctx.WorkPath("ingest/session.yaml");
  formats::Diagnostics diag;
  const formats::SessionMeta meta =
      formats::SessionMetaFromYaml(formats::LoadYamlFile(session_path), session_path, &diag);
  if (!diag.ok()) {
    const auto& p = diag.problems().front();
    throw DataError(formats::FormatError::Compose(session_path, p.line, p.message));
  }
  ctx.AddInput(session_path);
  // ROI: --set plan.roi_polygon / roi_z win over session.yaml.
  if (!opt.roi_polygon.empty()) {
    for (size_t i = 0; i + 1 < opt.roi_polygon.size(); i += 2) {
      in.roi.polygon.emplace_back(opt.roi_polygon[i], opt.roi_polygon[i + 1]);
    }
  } else if (meta.roi.present) {
    in.roi.polygon = meta.roi.polygon;
  } else {
    throw DataError(session_path + ": roi: absent, and plan.roi_polygon is not set");
  }
  if (!opt.roi_z.empty()) {
    in.roi.z_min = opt.roi_z[0];
    in.roi.z_max = opt.roi_z[1];
  } else if (meta.roi.present) {
    in.roi.z_min = meta.roi.z_min;
    in.roi.z_max = meta.roi.z_max;
  } else {
    throw DataError(session_path + ": roi: absent, and plan.roi_z is not set");
  }
  const auto& g = meta.gimbal;
  // The stationary scan turns about the pitch axis: its centre is that axis' origin.
  in.scan_centre_height_m = (g.base_from_yaw * g.yaw_from_pitch).translation().z();
  const Isometry3d base_from_lidar0 =
      BaseFromLidar(g.base_from_yaw, g.yaw_from_pitch, g.pitch_from_lidar, 0, 0);
  // The coarse trajectory and map (the map's `frame` field is a row of the trajectory).
  const std::string tum_path = ctx.WorkPath("coarse/trajectory.tum");
  const std::string map_path = ctx.WorkPath("coarse/map.ply");
  const auto traj = formats::ReadTum(tum_path);
  if (traj.empty()) throw DataError(tum_path + ": no poses");
  for (const auto& p : traj) in.trajectory.push_back(p.pose.translation());
  formats::PlyData ply = formats::ReadPly(map_path);
  const formats::ScalarField* frame = ply.cloud.Find("frame");
  if (frame == nullptr) throw DataError(map_path + ": no per-point 'frame' field");
  in.points = std::move(ply.cloud.xyz);
  in.origins.reserve(in.points.size());
  for (size_t k = 0; k < in.points.size(); ++k) {
    const double f = frame->values[k];
    if (!(f >= 0 && f < double(traj.size())) || f != std::floor(f)) {
      throw DataError(map_path + ": vertex " + std::to_string(k) + ": frame " + std::to_string(f) +
                      " is not a row of " + tum_path);
    }
    in.origins.push_back((traj[size_t(f)].pose * base_from_lidar0).translation());
  }
  ctx.AddInput(tum_path);
  ctx.AddInput(map_path);
  ctx.log().info("coarse map: {} points, trajectory: {} poses, ROI: {} vertices, z {}..{} m",
                 in.points.size(), traj.size(), in.roi.polygon.size(), in.roi.z_min, in.roi.z_max);
  return in;
}

std::string ViewpointsYaml(const PlanResult& r) {
  YAML::Node root;
  YAML::Node list(YAML::NodeType::Sequence);
  for (size_t i = 0; i < r.viewpoints.size(); ++i) {
    const PlannedViewpoint& v = r.viewpoints[i];
    YAML::Node e;
    char id[16];
    std::snprintf(id, sizeof id, "S%02d", int(i) + 1);
    e["id"] = id;
    e["x"] = formats::YamlNum(std::round(v.base.x() * 1e3) / 1e3);
    e["y"] = formats::YamlNum(std::round(v.base.y() * 1e3) / 1e3);
    e["z"] = formats::YamlNum(std::round(v.base.z() * 1e3) / 1e3);
    e["yaw_deg"] = formats::YamlNum(std::round(v.yaw_deg * 10) / 10);
    e["expected_coverage"] =
        formats::YamlNum(std::round(1e4 * v.covered / double(r.samples.size())) / 1e4);
    e["cumulative_coverage"] = formats::YamlNum(std::round(v.cumulative * 1e4) / 1e4);
    e["overlap_with_previous"] = formats::YamlNum(std::round(v.overlap_prev * 1e4) / 1e4);
    e["path_from_previous_m"] = formats::YamlNum(std::round(v.leg_m * 100) / 100);
    list.push_back(e);
  }
  root["viewpoints"] = list;
  return "# hybridmap plan: stationary viewpoints in driving order (map frame; x, y, z of the\n"
         "# base on the floor [m], yaw_deg heading [deg]; coverage shares of the ROI surface\n"
         "# samples; overlap = shared samples / the smaller scan's samples). Read by\n"
         "# `hybridmap simulate --stations`.\n" +
         formats::YamlToString(root);
}

formats::PointCloud SamplesCloud(const PlanResult& r) {
  formats::PointCloud c;
  for (const auto& s : r.samples) c.xyz.push_back(s.p);
  const std::vector<std::string> names = {"nx", "ny", "nz"};
  for (int a = 0; a < 3; ++a) {
    auto& f = c.AddField(names[size_t(a)], formats::ScalarType::kFloat32);
    for (size_t k = 0; k < r.samples.size(); ++k) f.values[k] = r.samples[k].n[a];
  }
  auto& cov = c.AddField("covered_by", formats::ScalarType::kInt32);
  for (size_t k = 0; k < r.samples.size(); ++k) cov.values[k] = r.times_covered[k];
  auto& pts = c.AddField("points", formats::ScalarType::kInt32);
  for (size_t k = 0; k < r.samples.size(); ++k) pts.values[k] = r.samples[k].points;
  return c;
}

nlohmann::json CoverageJson(const PlanResult& r, double seconds) {
  nlohmann::json j;
  const int n = int(r.samples.size());
  j["samples"] = n;
  j["coverable_samples"] = r.coverable;
  j["coverage"] = r.coverage;
  j["coverable_share"] = double(r.coverable) / n;
  j["viewpoints"] = r.viewpoints.size();
  j["target_reached"] = r.selection.converged;
  j["greedy_viewpoints"] = r.selection.greedy_viewpoints;
  j["lazy_evaluations"] = r.selection.evaluations;
  j["candidates"] = r.candidates.size();
  j["dropped"] = r.selection.dropped;
  j["swapped"] = r.selection.swapped;
  j["route_m"] = r.route.length_m;
  j["route_nearest_neighbour_m"] = r.route.nearest_neighbour_m;
  j["two_opt_moves"] = r.route.two_opt_moves;
  j["grid_baseline"] = {{"viewpoints", r.grid_baseline.chosen.size()},
                        {"spacing_m", r.grid_baseline.step * r.candidate_spacing_m},
                        {"step_cells", r.grid_baseline.step},
                        {"coverage", double(r.grid_baseline.covered) / n}};
  std::vector<int> times(3, 0);  // samples covered by 0, 1, 2+ scans
  for (int t : r.times_covered) ++times[size_t(std::min(t, 2))];
  j["samples_by_scans"] = {{"0", times[0]}, {"1", times[1]}, {"2+", times[2]}};
  nlohmann::json per = nlohmann::json::array();
  for (size_t i = 0; i < r.viewpoints.size(); ++i) {
    const auto& v = r.viewpoints[i];
    per.push_back({{"index", i + 1},
                   {"covered", v.covered},
                   {"gain", v.gain},
                   {"gain_share", double(v.gain) / n},
                   {"cumulative", v.cumulative},
                   {"overlap_with_previous", v.overlap_prev}});
  }
  j["per_viewpoint"] = per;
  j["planning_s"] = seconds;
  return j;
}

}  // namespace hm::plan
