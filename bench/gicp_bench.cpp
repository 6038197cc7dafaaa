// GICP benchmark: our core on 1 and 2 threads vs PCL's GeneralizedIterativeClosestPoint, same
// run, same inputs. Both get the same downsampled points and matching settings (k, ε, max
// correspondence distance, iteration cap, convergence epsilons); each timing covers what a
// caller pays from those points to a pose: k-d trees, covariances and the iterations.
//
//   gicp_bench [--pair-dir DIR] [--repeats N] [--methods 1,2,pcl]
//              [--cases real025,real010,station]
//
// --methods and --cases pick which of ours on 1 / 2 threads and PCL run on which pairs (all
// by default; subsets are for profiling).
// Prints Markdown tables (medians over N interleaved runs) for docs/BENCHMARKS.md.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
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

// One registration's outcome; the timing is filled in by the caller.
struct Outcome {
  Eigen::Isometry3d pose;
  int iterations;
  bool converged;
};

struct Method {
  std::string name;
  std::function<Outcome()> run;  // one full registration from the downsampled points
};

Method Ours(const Case& c, GicpOptions o, int threads) {
  o.num_threads = threads;
  return {"hybridmap GICP, " + std::to_string(threads) + " thread" + (threads > 1 ? "s" : ""),
          [&c, o] {
            const hm::GicpCloud target(c.target, o), source(c.source, o);
            const GicpResult r = hm::AlignGicp(target, source, c.initial, o);
            return Outcome{r.target_from_source, r.iterations, r.converged};
          }};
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

// PCL 1.13's GICP is single-threaded. Its convergence test is on the largest change of a
// rotation-matrix entry (≈ angle [rad]) and of a translation component [m], close to ours.
Method Pcl(const Case& c, const GicpOptions& o) {
  const auto target = ToPcl(c.target), source = ToPcl(c.source);
  return {"PCL GeneralizedIterativeClosestPoint", [&c, o, target, source] {
            // A fresh object per run, so that PCL too builds its trees and covariances.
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
            Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
            T.matrix() = gicp.getFinalTransformation().cast<double>();
            // Back onto SO(3): PCL hands back a float matrix.
            T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
            // PCL also reports "converged" when it merely ran out of iterations.
            const bool converged = gicp.hasConverged() && gicp.iterations() < o.max_iterations;
            return Outcome{T, gicp.iterations(), converged};
          }};
}

Case RealPair(const std::string& dir, double voxel_m) {
  Case c;
  char name[96];
  std::snprintf(name, sizeof(name), "small_gicp pair (real, %.2f m voxels, from identity)",
                voxel_m);
  c.name = name;
  c.target = hm::VoxelDownsample(hm::formats::ReadPly(dir + "/target.ply").cloud.xyz, voxel_m);
  c.source = hm::VoxelDownsample(hm::formats::ReadPly(dir + "/source.ply").cloud.xyz, voxel_m);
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

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  for (const char ch : list + ",") {
    if (ch != ',') {
      item += ch;
    } else if (!item.empty()) {
      out.push_back(item);
      item.clear();
    }
  }
  return out;
}

double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

// CPU time of the whole process [ms]: on a machine shared with other jobs it shows the work a
// method did, whatever share of the cores it was given (for 2 threads it includes OpenMP's
// spin-waiting at barriers).
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Runs the methods interleaved (so that load from other processes on the machine falls on
// all of them alike) and prints one Markdown table: median and best wall time, median CPU.
void RunCase(const Case& c, const std::vector<Method>& methods, int repeats) {
  const size_t n = methods.size();
  std::vector<std::vector<double>> wall(n), cpu(n);
  std::vector<Outcome> outcome(n);
  for (int rep = 0; rep < repeats; ++rep) {
    // The order rotates run by run, so that no method always follows the same neighbour
    // (whose cache footprint or lingering threads it would inherit).
    for (size_t step = 0; step < n; ++step) {
      const size_t m = (step + static_cast<size_t>(rep)) % n;
      const double c0 = ProcessCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      outcome[m] = methods[m].run();
      const auto t1 = std::chrono::steady_clock::now();
      cpu[m].push_back(ProcessCpuMs() - c0);
      wall[m].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
  }
  std::vector<double> wall_ms(n), best_ms(n), cpu_ms(n);
  for (size_t m = 0; m < n; ++m) {
    wall_ms[m] = Median(wall[m]);
    best_ms[m] = *std::min_element(wall[m].begin(), wall[m].end());
    cpu_ms[m] = Median(cpu[m]);
  }
  std::printf("\n### %s\n\n%zu target / %zu source points after downsampling.\n\n", c.name.c_str(),
              c.target.size(), c.source.size());
  // Speed-ups are against PCL when it ran: its time over ours, in wall and in CPU time.
  size_t ref = n;
  for (size_t m = 0; m < n; ++m) {
    if (methods[m].name.rfind("PCL", 0) == 0) ref = m;
  }
  auto ratio = [&](const std::vector<double>& v, size_t m) {
    char buf[32];
    if (ref == n) return std::string("-");
    std::snprintf(buf, sizeof(buf), "%.1fx", v[ref] / v[m]);
    return std::string(buf);
  };
  std::printf(
      "| method | wall [ms] | best wall [ms] | CPU [ms] | speed-up vs PCL, wall | "
      "speed-up vs PCL, CPU | iterations | converged | translation error [mm] | "
      "rotation error [deg] |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---|---:|---:|\n");
  for (size_t m = 0; m < n; ++m) {
    const Outcome& r = outcome[m];
    std::printf("| %s | %.1f | %.1f | %.1f | %s | %s | %d | %s | %.2f | %.4f |\n",
                methods[m].name.c_str(), wall_ms[m], best_ms[m], cpu_ms[m],
                ratio(wall_ms, m).c_str(), ratio(cpu_ms, m).c_str(), r.iterations,
                r.converged ? "yes" : "no", 1000.0 * hm::TranslationDistance(r.pose, c.reference),
                hm::RotationAngle(r.pose, c.reference) * 180.0 / hm::test::kPi);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string pair_dir = std::string(HM_TEST_DATA_DIR) + "/small_gicp_pair";
  int repeats = 5;
  std::string methods = "1,2,pcl";
  std::string case_list = "real025,real010,station";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pair-dir" && i + 1 < argc) {
      pair_dir = argv[++i];
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (a == "--methods" && i + 1 < argc) {
      methods = argv[++i];
    } else if (a == "--cases" && i + 1 < argc) {
      case_list = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: gicp_bench [--pair-dir DIR] [--repeats N] [--methods 1,2,pcl]\n"
                   "                  [--cases real025,real010,station]\n");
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
    const double load_before = LoadAverage();
    std::vector<Case> cases;
    for (const std::string& name : Split(case_list)) {
      if (name == "real025") {
        cases.push_back(RealPair(pair_dir, 0.25));
      } else if (name == "real010") {
        cases.push_back(RealPair(pair_dir, 0.1));
      } else if (name == "station") {
        cases.push_back(StationPair());
      } else {
        std::fprintf(stderr, "gicp_bench: --cases: unknown case '%s'\n", name.c_str());
        return 2;
      }
    }
    for (const Case& c : cases) {
      std::vector<Method> run;
      for (const std::string& m : Split(methods)) {
        if (m == "1" || m == "2") {
          run.push_back(Ours(c, options, std::stoi(m)));
        } else if (m == "pcl") {
          run.push_back(Pcl(c, options));
        } else {
          std::fprintf(stderr, "gicp_bench: --methods: unknown method '%s'\n", m.c_str());
          return 2;
        }
      }
      RunCase(c, run, repeats);
    }
    std::printf("\n1-minute load average before / after: %.2f / %.2f (2 cores).\n", load_before,
                LoadAverage());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gicp_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
