// The initial alignment of the map to the TLS: a given guess, control points, or a global
// feature search (register.h). Pure: clouds in, a pose and its figures out.
#include <cmath>

#include "stages/common/geometry.h"
#include "stages/common/stage.h"
#include "stages/register/register.h"

namespace hm::reg {

InitialResult InitialAlignment(const Points& tls, const Points& map,
                               const std::optional<Eigen::Isometry3d>& guess_tls_from_map,
                               const Points& cp_map, const Points& cp_tls, const RegisterOptions& o,
                               spdlog::logger* log) {
  const std::string& m = o.initial_alignment;
  const bool auto_mode = m == "auto";
  InitialResult r;
  if (m == "guess" || (auto_mode && guess_tls_from_map)) {
    if (!guess_tls_from_map) {
      throw DataError("register: initial_alignment=guess but tls.yaml has no initial_guess");
    }
    r.method = "guess";
    r.tls_from_map = *guess_tls_from_map;
    return r;
  }
  if (m == "control_points" || (auto_mode && cp_map.size() >= 3)) {
    const Eigen::Isometry3d T = UmeyamaRigid(cp_map, cp_tls);
    double sq = 0;
    for (size_t i = 0; i < cp_map.size(); ++i) sq += (T * cp_map[i] - cp_tls[i]).squaredNorm();
    r.method = "control_points";
    r.control_points = cp_map.size();
    r.control_point_rmse_m = std::sqrt(sq / double(cp_map.size()));
    r.tls_from_map = T;
    return r;
  }
  r.method = "global";
  if (o.global_method == "levelled") {
    log->info("global alignment (FPFH, 4-DoF 2-point RANSAC) of {} map points to {} TLS points",
              map.size(), tls.size());
    const FeatureMatches fm = FpfhMatches(tls, map, o);
    log->info("{} FPFH matches between {} map and {} TLS voxels", fm.matches.size(),
              fm.source.size(), fm.target.size());
    // A fixed seed: the same inputs give the same pose.
    const LevelledResult g = LevelledRansac(fm.target, fm.source, fm.matches, o.global_iterations,
                                            o.ransac_inlier_distance_m, 1);
    r.feature_matches = fm.matches.size();
    r.ransac_inliers = g.inliers;
    r.ransac_hypothesis_inliers = g.hypothesis_inliers;
    const Eigen::Isometry3d& T = g.target_from_source;
    log->info(
        "levelled RANSAC: {} inlier matches (best sample {}): yaw {:.3f} deg, t {:.3f} {:.3f} "
        "{:.3f} m",
        g.inliers, g.hypothesis_inliers, std::atan2(T(1, 0), T(0, 0)) / kDeg, T(0, 3), T(1, 3),
        T(2, 3));
    if (g.inliers < o.global_min_inliers) {
      throw DataError("register: global alignment (FPFH + levelled RANSAC) found " +
                      std::to_string(g.inliers) + " consistent matches, fewer than " +
                      "register.global_min_inliers (" + std::to_string(o.global_min_inliers) +
                      "); give tls.yaml an initial_guess or control_points");
    }
    r.tls_from_map = g.target_from_source;
    return r;
  }
  log->info("global alignment (FPFH + RANSAC) of {} map points to {} TLS points", map.size(),
            tls.size());
  const GlobalResult g = GlobalAlign(tls, map, o);
  r.ransac_converged = g.converged;
  r.ransac_inliers = g.inliers;
  r.ransac_fitness_m2 = g.fitness;
  if (!g.converged) {
    throw DataError("register: global alignment (FPFH + RANSAC) found no pose with " +
                    std::to_string(o.ransac_min_inlier_fraction) +
                    " inliers; give tls.yaml an initial_guess or control_points");
  }
  r.tls_from_map = g.target_from_source;
  return r;
}

nlohmann::json InitialJson(const InitialResult& r, const RegisterOptions& o) {
  nlohmann::json j;
  j["method"] = r.method;
  if (r.method == "control_points") {
    j["control_points"] = r.control_points;
    j["control_point_rmse_m"] = r.control_point_rmse_m;
  } else if (r.method == "global") {
    j["global_method"] = o.global_method;
    if (o.global_method == "levelled") {
      j["feature_matches"] = r.feature_matches;
      j["ransac_hypothesis_inliers"] = r.ransac_hypothesis_inliers;
    } else {
      j["ransac_converged"] = r.ransac_converged;
      j["ransac_fitness_m2"] = r.ransac_fitness_m2;
    }
    j["ransac_inliers"] = r.ransac_inliers;
  }
  return j;
}

}  // namespace hm::reg
