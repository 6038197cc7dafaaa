// GICP benchmark: our core on 1 and 2 threads vs PCL's GeneralizedIterativeClosestPoint, same
// run, same inputs. Both get the same downsampled points and matching settings (k, ε, max
// correspondence distance, iteration cap, convergence epsilons); each timing covers what a
// caller pays from those points to a pose: k-d trees, covariances and the iterations.
//
//   gicp_bench [--pair-dir DIR] [--repeats N]
//
// Prints a Markdown table (median wall time over N runs) for docs/BENCHMARKS.md.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "formats/ply.h"
#include "stages/common/geometry.h"
#include "stages/common/gicp.h"
#include "tests/support/gicp_fixtures.h"

namespace {

using hm::GicpOptions;
using hm::GicpResult;

struct Case {
  std::string name;
  std::vector<Eigen::Vector3d> target, source;
  Eigen::Isometry3d initial, reference;  // target_from_source
};

struct Row {
  std::string method;
  double median_ms;
  Eigen::Isometry3d pose;
  int iterations;
  bool converged;
};

double MedianMs(int repeats, const std::function<void()>& run) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

Row RunOurs(const Case& c, GicpOptions o, int threads, int repeats) {
  o.num_threads = threads;
  GicpResult r;
  const double ms = MedianMs(repeats, [&] {
    const hm::GicpCloud target(c.target, o), source(c.source, o);
    r = hm::AlignGicp(target, source, c.initial, o);
  });
  return {"hybridmap GICP, " + std::to_string(threads) + " thread" + (threads > 1 ? "s" : ""), ms,
          r.target_from_source, r.iterations, r.converged};
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3d>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(pts.size());
  for (const auto& p : pts) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
  return cloud;
}

// PCL keeps its iteration count protected; a subclass is the supported way to read it.
class PclGicp : public pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

Row RunPcl(const Case& c, const GicpOptions& o, int repeats) {
  const auto target = ToPcl(c.target), source = ToPcl(c.source);
  Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
  int iterations = 0;
  bool converged = false;
  const double ms = MedianMs(repeats, [&] {
    // A fresh object per run, so that PCL too builds its k-d trees and covariances each time.
    PclGicp gicp;
    gicp.setMaximumIterations(o.max_iterations);
    gicp.setMaxCorrespondenceDistance(o.max_correspondence_distance_m);
    gicp.setCorrespondenceRandomness(o.num_neighbors);  // k for the covariances
    gicp.setRotationEpsilon(o.rotation_epsilon_rad);
    gicp.setTransformationEpsilon(o.translation_epsilon_m);
    gicp.setInputTarget(target);
    gicp.setInputSource(source);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    gicp.align(aligned, c.initial.matrix().cast<float>());
    pose = gicp.getFinalTransformation();
    iterations = gicp.iterations();
    converged = gicp.hasConverged();
  });
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = pose.cast<double>();
  // Back onto SO(3): PCL hands back a float matrix.
  T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return {"PCL GeneralizedIterativeClosestPoint", ms, T, iterations, converged};
}

Case RealPair(const std::string& dir) {
  Case c;
  c.name = "small_gicp pair (real, 0.25 m voxels, from identity)";
  c.target = hm::VoxelDownsample(hm::formats::ReadPly(dir + "/target.ply").cloud.xyz, 0.25);
  c.source = hm::VoxelDownsample(hm::formats::ReadPly(dir + "/source.ply").cloud.xyz, 0.25);
  c.initial = Eigen::Isometry3d::Identity();
  c.reference = hm::test::ReadMatrix4Text(dir + "/T_target_source.txt");
  return c;
}

// Two station scans of the synthetic room (as in gicp_test), started from a prior off by
// 20 cm / 3° like fine's gimbal/station priors.
Case StationPair() {
  namespace t = hm::test;
  const auto scene = t::SyntheticRoom();
  const Eigen::Isometry3d world_from_a = t::PoseYpr(-2.0, -1.0, 1.2, 0.0, 1.0, -0.5);
  const Eigen::Isometry3d world_from_b = t::PoseYpr(1.5, 0.2, 1.3, 35.0, -2.0, 1.5);
  Case c;
  c.name = "synthetic station pair (2 cm noise, 0.1 m voxels, prior off 20 cm / 3 deg)";
  c.target = hm::VoxelDownsample(t::SimulateStationScan(scene, world_from_a, 120000, 0.02, 1), 0.1);
  c.source = hm::VoxelDownsample(t::SimulateStationScan(scene, world_from_b, 120000, 0.02, 2), 0.1);
  c.reference = world_from_a.inverse() * world_from_b;
  c.initial =
      c.reference * hm::MakeIsometry(Eigen::Vector3d(1, -2, 2).normalized() * 3.0 * t::kPi / 180,
                                     Eigen::Vector3d(0.12, -0.1, 0.12));
  return c;
}

void Report(const Case& c, const std::vector<Row>& rows) {
  std::printf("\n### %s\n\n%zu target / %zu source points after downsampling.\n\n", c.name.c_str(),
              c.target.size(), c.source.size());
  std::printf(
      "| method | median time [ms] | speed-up vs PCL | iterations | converged | "
      "translation error [mm] | rotation error [deg] |\n");
  std::printf("|---|---:|---:|---:|---|---:|---:|\n");
  const double pcl_ms = rows.back().median_ms;
  for (const Row& r : rows) {
    std::printf("| %s | %.1f | %.1fx | %d | %s | %.2f | %.4f |\n", r.method.c_str(), r.median_ms,
                pcl_ms / r.median_ms, r.iterations, r.converged ? "yes" : "no",
                1000.0 * hm::TranslationDistance(r.pose, c.reference),
                hm::RotationAngle(r.pose, c.reference) * 180.0 / hm::test::kPi);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string pair_dir = std::string(HM_SHARED_DATA_DIR) + "/small_gicp_pair";
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pair-dir" && i + 1 < argc) {
      pair_dir = argv[++i];
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: gicp_bench [--pair-dir DIR] [--repeats N]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (repeats < 1) {
    std::fprintf(stderr, "gicp_bench: --repeats must be >= 1\n");
    return 2;
  }
  const GicpOptions options = hm::test::GicpTestOptions();
  std::printf(
      "k = %d, epsilon = %g, max correspondence distance = %g m, max iterations = %d, "
      "rotation/translation epsilon = %g rad / %g m; median of %d runs.\n",
      options.num_neighbors, options.covariance_epsilon, options.max_correspondence_distance_m,
      options.max_iterations, options.rotation_epsilon_rad, options.translation_epsilon_m, repeats);
  try {
    for (const Case& c : {RealPair(pair_dir), StationPair()}) {
      std::vector<Row> rows;
      rows.push_back(RunOurs(c, options, 1, repeats));
      rows.push_back(RunOurs(c, options, 2, repeats));
      rows.push_back(RunPcl(c, options, repeats));
      Report(c, rows);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gicp_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
