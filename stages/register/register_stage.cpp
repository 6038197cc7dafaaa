// The register stage adapter: options, choice of the map, TLS input, outputs in W/register/.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/atomic_file.h"
#include "formats/ply.h"
#include "formats/session_index.h"
#include "stages/common/geometry.h"
#include "stages/register/register.h"
#include "stages/register/tls_input.h"

namespace hm::reg {
namespace fs = std::filesystem;

void RegisterOptions::Bind(OptionBinder& b) {
  b.String("map_path", &map_path,
           "Map to register (PLY/PCD/LAS); empty = W/fine/map.ply when present, else "
           "W/coarse/map.ply; a relative path is relative to the work dir");
  b.String("initial_alignment", &initial_alignment,
           "auto: tls.yaml's transform, else its control points, else global; or force one",
           {"auto", "guess", "control_points", "global"});
  b.Double("voxel_size_m", &voxel_size_m, "m", "Voxel downsampling of both clouds for GICP", 0.001,
           10);
  b.Bool("oblique_grid", &oblique_grid,
         "That voxel grid oblique to the clouds' axes: a grid parallel to a noisy map's walls "
         "shifts each wall towards its voxels' middles (docs/register.md)");
  b.Doubles("gicp_max_correspondence_m", &gicp_max_correspondence_m, "m",
            "One GICP run per entry (coarse to fine pair distance limits)", 1, 10, 1e-4, 100);
  b.Int("gicp_max_iterations", &gicp_max_iterations, "", "GICP iterations per run", 1, 10000);
  b.Int("gicp_num_neighbors", &gicp_num_neighbors, "", "Neighbours for the point covariances", 5,
        200);
  b.Double("gicp_epsilon_m", &gicp_epsilon_m, "m", "GICP stops when its step is below this", 1e-9,
           0.1);
  b.Double("gicp_rotation_epsilon_rad", &gicp_rotation_epsilon_rad, "rad",
           "... and its rotation below this", 1e-12, 0.1);
  b.Double("gicp_covariance_epsilon", &gicp_covariance_epsilon, "",
           "GICP plane regularization: smallest covariance eigenvalue relative to the others", 1e-6,
           1);
  b.Double("gicp_damping", &gicp_damping, "", "Levenberg damping of the GICP Hessian", 0, 1e6);
  b.Int("gicp_min_inliers", &gicp_min_inliers, "", "Fewer GICP pairs: not converged", 6, 100000000);
  b.Double("global_voxel_size_m", &global_voxel_size_m, "m",
           "Voxel downsampling for the FPFH global search", 0.01, 10);
  b.Double("fpfh_normal_radius_m", &fpfh_normal_radius_m, "m", "Normal radius for FPFH", 0.01, 100);
  b.Double("fpfh_feature_radius_m", &fpfh_feature_radius_m, "m", "FPFH descriptor radius", 0.01,
           100);
  b.Int("ransac_iterations", &ransac_iterations, "", "prerejective: RANSAC hypotheses", 100,
        100000000);
  b.Double("ransac_inlier_distance_m", &ransac_inlier_distance_m, "m", "RANSAC inlier distance",
           1e-3, 100);
  b.Double("ransac_min_inlier_fraction", &ransac_min_inlier_fraction, "",
           "RANSAC accepts a pose above this inlier share", 0, 1);
  b.String("global_method", &global_method,
           "levelled: both clouds z-up, 2-point RANSAC on yaw + translation; prerejective: "
           "PCL's 6-DoF SampleConsensusPrerejective",
           {"levelled", "prerejective"});
  b.Int("global_iterations", &global_iterations, "",
        "levelled: 2-match samples drawn by the global search", 100, 2000000000);
  b.Int("global_min_inliers", &global_min_inliers, "",
        "levelled: fewer inlier feature matches fail the global search", 3, 100000000);
  b.Double("overlap_distance_m", &overlap_distance_m, "m",
           "A map point with a TLS point this close counts as overlapping", 1e-4, 10);
  b.Double("min_overlap", &min_overlap, "", "Fail when the overlap share is below this", 0, 1);
  b.Int("num_threads", &num_threads, "", "Threads", 1, 256);
}

bool RegisterOptions::Check(std::string* why) const {
  if (fpfh_feature_radius_m <= fpfh_normal_radius_m) {
    *why = "fpfh_feature_radius_m must exceed fpfh_normal_radius_m";
    return false;
  }
  for (size_t i = 1; i < gicp_max_correspondence_m.size(); ++i) {
    if (gicp_max_correspondence_m[i] > gicp_max_correspondence_m[i - 1]) {
      *why = "gicp_max_correspondence_m must not increase";
      return false;
    }
  }
  return true;
}

namespace {

std::string ChooseMap(const RegisterOptions& o, RunContext& ctx) {
  if (!o.map_path.empty()) {
    const fs::path p(o.map_path);
    return p.is_absolute() ? p.string() : ctx.WorkPath(o.map_path);
  }
  for (const char* rel : {"fine/map.ply", "coarse/map.ply"}) {
    if (fs::exists(ctx.WorkPath(rel))) return ctx.WorkPath(rel);
  }
  throw DataError("register: no map to register: neither " + ctx.WorkPath("fine/map.ply") +
                  " nor " + ctx.WorkPath("coarse/map.ply") + " exists (run fine or coarse)");
}

std::string FormatOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty()) ext = ext.substr(1);
  for (auto& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

nlohmann::json MatrixJson(const Eigen::Isometry3d& T) {
  nlohmann::json m = nlohmann::json::array();
  for (int i = 0; i < 16; ++i) m.push_back(T.matrix()(i / 4, i % 4));
  return m;
}

// The initial tls_from_map and the name of the method that gave it.
Eigen::Isometry3d Initial(const RegisterOptions& o, const TlsReference& ref, const Points& map,
                          RunContext& ctx, nlohmann::json* out) {
  const std::string& m = o.initial_alignment;
  const bool auto_mode = m == "auto";
  if (m == "guess" || (auto_mode && ref.guess_tls_from_map)) {
    if (!ref.guess_tls_from_map) {
      throw DataError("register: initial_alignment=guess but tls.yaml has no initial_guess");
    }
    (*out)["method"] = "guess";
    return *ref.guess_tls_from_map;
  }
  if (m == "control_points" || (auto_mode && ref.cp_map.size() >= 3)) {
    const Eigen::Isometry3d T = UmeyamaRigid(ref.cp_map, ref.cp_tls);
    double sq = 0;
    for (size_t i = 0; i < ref.cp_map.size(); ++i)
      sq += (T * ref.cp_map[i] - ref.cp_tls[i]).squaredNorm();
    (*out)["method"] = "control_points";
    (*out)["control_points"] = ref.cp_map.size();
    (*out)["control_point_rmse_m"] = std::sqrt(sq / double(ref.cp_map.size()));
    return T;
  }
  (*out)["method"] = "global";
  (*out)["global_method"] = o.global_method;
  if (o.global_method == "levelled") {
    ctx.log().info(
        "global alignment (FPFH, 4-DoF 2-point RANSAC) of {} map points to {} TLS points",
        map.size(), ref.points.size());
    const FeatureMatches fm = FpfhMatches(ref.points, map, o);
    ctx.log().info("{} FPFH matches between {} map and {} TLS voxels", fm.matches.size(),
                   fm.source.size(), fm.target.size());
    // A fixed seed: the same inputs give the same pose.
    const LevelledResult g = LevelledRansac(fm.target, fm.source, fm.matches, o.global_iterations,
                                            o.ransac_inlier_distance_m, 1);
    (*out)["feature_matches"] = fm.matches.size();
    (*out)["ransac_inliers"] = g.inliers;
    (*out)["ransac_hypothesis_inliers"] = g.hypothesis_inliers;
    const Eigen::Isometry3d& T = g.target_from_source;
    ctx.log().info(
        "levelled RANSAC: {} inlier matches (best sample {}): yaw {:.3f} deg, t {:.3f} {:.3f} "
        "{:.3f} m",
        g.inliers, g.hypothesis_inliers, std::atan2(T(1, 0), T(0, 0)) * 180 / M_PI, T(0, 3),
        T(1, 3), T(2, 3));
    if (g.inliers < o.global_min_inliers) {
      throw DataError("register: global alignment (FPFH + levelled RANSAC) found " +
                      std::to_string(g.inliers) + " consistent matches, fewer than " +
                      "register.global_min_inliers (" + std::to_string(o.global_min_inliers) +
                      "); give tls.yaml an initial_guess or control_points");
    }
    return g.target_from_source;
  }
  ctx.log().info("global alignment (FPFH + RANSAC) of {} map points to {} TLS points", map.size(),
                 ref.points.size());
  const GlobalResult g = GlobalAlign(ref.points, map, o);
  (*out)["ransac_converged"] = g.converged;
  (*out)["ransac_inliers"] = g.inliers;
  (*out)["ransac_fitness_m2"] = g.fitness;
  if (!g.converged) {
    throw DataError("register: global alignment (FPFH + RANSAC) found no pose with " +
                    std::to_string(o.ransac_min_inlier_fraction) +
                    " inliers; give tls.yaml an initial_guess or control_points");
  }
  return g.target_from_source;
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const RegisterOptions&>(base);
  const std::string index_path = ctx.WorkPath("ingest/index.json");
  const formats::SessionIndex index = formats::ReadSessionIndex(index_path);
  ctx.AddInput(index_path);
  const TlsReference ref = ReadTlsReference(index.tls);
  for (const auto& note : ref.notes) ctx.log().info("{}", note);
  ctx.AddInput(index.tls.yaml_path);
  for (const auto& p : index.tls.scan_paths) ctx.AddInput(p);
  const std::string map_path = ChooseMap(o, ctx);
  const Points map = ReadCloudPositions(map_path, FormatOf(map_path));
  ctx.AddInput(map_path);
  if (map.empty()) throw DataError(map_path + ": the map holds no points");
  ctx.log().info("map {} ({} points), TLS {} scan(s), {} points", map_path, map.size(),
                 ref.scan_points.size(), ref.points.size());

  nlohmann::json report;
  report["map"] = map_path;
  report["map_points"] = map.size();
  report["tls_points"] = ref.points.size();
  nlohmann::json init;
  const Eigen::Isometry3d T0 = Initial(o, ref, map, ctx, &init);
  init["tls_from_map"] = MatrixJson(T0);
  report["initial"] = init;
  ctx.log().info("initial alignment: {}", init["method"].get<std::string>());

  const FineResult fine = FineAlign(ref.points, map, T0, o);
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : fine.runs) {
    runs.push_back({{"max_correspondence_m", r.max_correspondence_m},
                    {"converged", r.converged},
                    {"iterations", r.iterations},
                    {"inliers", r.inliers},
                    {"fitness_m2", r.fitness},
                    {"message", r.message}});
    ctx.log().info(
        "GICP at {} m: converged {} after {} iterations, {} pairs, fitness {:.3e} "
        "m^2 ({})",
        r.max_correspondence_m, r.converged, r.iterations, r.inliers, r.fitness, r.message);
  }
  report["gicp"] = runs;
  report["converged"] = fine.converged;
  if (!fine.converged) throw DataError("register: GICP did not converge (see log)");
  const Eigen::Isometry3d T = fine.target_from_source;

  // Residuals of the (downsampled) map against every TLS point.
  Points moved = Downsample(map, o.voxel_size_m);
  for (auto& p : moved) p = T * p;
  const ResidualStats st =
      Residuals(NearestDistances(ref.points, moved, o.num_threads, o.overlap_distance_m),
                o.overlap_distance_m);
  report["residuals"] = {{"points", st.points},     {"overlapping", st.overlapping},
                         {"overlap", st.overlap},   {"mean_m", st.mean_m},
                         {"median_m", st.median_m}, {"rmse_m", st.rmse_m},
                         {"p95_m", st.p95_m},       {"max_m", st.max_m}};
  report["tls_from_map"] = MatrixJson(T);
  auto& mt = ctx.metrics();
  mt["initial_method"] = init["method"];
  mt["fitness_m2"] = fine.runs.back().fitness;
  mt["overlap_percent"] = 100.0 * st.overlap;
  mt["residual_mean_mm"] = 1000 * st.mean_m;
  mt["residual_median_mm"] = 1000 * st.median_m;
  mt["residual_rmse_mm"] = 1000 * st.rmse_m;
  mt["residual_p95_mm"] = 1000 * st.p95_m;
  const std::string truth = index.truth_dir + "/tls_from_map.txt";
  if (index.has_truth && fs::exists(truth)) {
    const Eigen::Isometry3d Tt = ReadMatrixText(truth);
    ctx.AddInput(truth);
    const double e_mm = 1000 * TranslationDistance(T, Tt);
    const double e_deg = RotationAngle(T, Tt) * 180.0 / M_PI;
    report["truth_error"] = {{"translation_mm", e_mm}, {"rotation_deg", e_deg}};
    mt["truth_translation_error_mm"] = e_mm;
    mt["truth_rotation_error_deg"] = e_deg;
    ctx.log().info("vs truth: {:.2f} mm, {:.4f} deg", e_mm, e_deg);
  }
  ctx.log().info("overlap {:.1f} %, residual median {:.2f} mm, RMSE {:.2f} mm", 100 * st.overlap,
                 1000 * st.median_m, 1000 * st.rmse_m);
  if (st.overlap < o.min_overlap) {
    throw DataError("register: overlap " + std::to_string(100 * st.overlap) + " % is below " +
                    "min_overlap; the alignment is not trusted");
  }

  // The registered TLS in the map frame, for metrics and for viewing next to the map.
  formats::PointCloud tls_map;
  tls_map.position_type = formats::ScalarType::kFloat64;
  const Eigen::Isometry3d map_from_tls = T.inverse();
  tls_map.xyz.reserve(ref.points.size());
  for (const auto& p : ref.points) tls_map.xyz.push_back(map_from_tls * p);
  formats::WritePly(ctx.StagePath("tls_in_map.ply"), tls_map);
  formats::WriteFileAtomic(ctx.StagePath("registration.json"), report.dump(2) + "\n");
  formats::WriteFileAtomic(ctx.StagePath("tls_from_map.txt"), MatrixText(T));
  for (const char* f : {"tls_from_map.txt", "registration.json", "tls_in_map.ply"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
}

}  // namespace

const StageDef& RegisterStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "register";
    d.info.summary = "Align the map to the TLS reference scans (initial guess or FPFH, GICP)";
    d.info.doc =
        "Reads the TLS scans named in tls/tls.yaml (E57, PTX, PLY, PCD, LAS) and the map (fine "
        "when "
        "present, else coarse, or register.map_path). The initial tls_from_map comes from "
        "tls.yaml (initial_guess, or >= 3 control_points by Umeyama) or a global FPFH + RANSAC "
        "search; GICP refines it. Writes W/register/tls_from_map.txt (4x4 row-major), "
        "registration.json (methods, GICP runs, overlap, residuals, error vs truth when the "
        "session has truth), tls_in_map.ply (the TLS points in the map frame) and the manifest.";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<RegisterOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::reg
