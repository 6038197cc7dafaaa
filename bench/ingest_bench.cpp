// Ingest benchmark: the two costs of ingest — parsing every PCD and hashing every file —
// measured side by side with their baselines in one run: PCL's pcl::io::loadPCDFile and
// coreutils' sha256sum; then the whole `hybridmap ingest` on the same session.
//
//   build-bench/bench/ingest_bench <session folder> <hybridmap binary>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "formats/pcd.h"
#include "formats/sha256.h"

namespace fs = std::filesystem;

namespace {
double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: ingest_bench <session folder> <hybridmap binary>\n";
    return 2;
  }
  const std::string session = argv[1], binary = argv[2];
  std::vector<std::string> pcds, all;
  uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(session)) {
    if (!e.is_regular_file()) continue;
    all.push_back(e.path().string());
    bytes += e.file_size();
    if (e.path().extension() == ".pcd") pcds.push_back(e.path().string());
  }
  std::cout << "session: " << all.size() << " files, " << bytes / 1e6 << " MB, " << pcds.size()
            << " PCD\n";
  size_t ours_pts = 0, pcl_pts = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (const auto& p : pcds) ours_pts += hm::formats::ReadPcd(p).size();
  const double ours_pcd = Seconds(t0);
  t0 = std::chrono::steady_clock::now();
  for (const auto& p : pcds) {
    pcl::PointCloud<pcl::PointXYZI> c;
    if (pcl::io::loadPCDFile(p, c) != 0) return 1;
    pcl_pts += c.size();
  }
  const double pcl_pcd = Seconds(t0);
  t0 = std::chrono::steady_clock::now();
  for (const auto& p : all) hm::formats::Sha256File(p);
  const double ours_sha = Seconds(t0);
  t0 = std::chrono::steady_clock::now();
  std::string cmd = "find '" + session + "' -type f -print0 | xargs -0 sha256sum > /dev/null";
  if (std::system(cmd.c_str()) != 0) return 1;
  const double coreutils_sha = Seconds(t0);
  const std::string work = fs::temp_directory_path() / "ingest_bench_work";
  fs::remove_all(work);
  t0 = std::chrono::steady_clock::now();
  cmd =
      "'" + binary + "' ingest --session '" + session + "' --work '" + work + "' > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return 1;
  const double ingest = Seconds(t0);
  fs::remove_all(work);
  std::printf("PCD parse, 1 thread: ours %.3f s (%zu pts), PCL loadPCDFile %.3f s (%zu pts)\n",
              ours_pcd, ours_pts, pcl_pcd, pcl_pts);
  std::printf("SHA-256, 1 thread: ours %.3f s (%.0f MB/s), sha256sum %.3f s (%.0f MB/s)\n",
              ours_sha, bytes / 1e6 / ours_sha, coreutils_sha, bytes / 1e6 / coreutils_sha);
  std::printf("hybridmap ingest (all checks, parallel): %.3f s\n", ingest);
  return 0;
}
