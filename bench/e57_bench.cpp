// Benchmark of the E57 writer and reader beside LAS (the baseline) on the same synthetic
// building as las_bench: walls, floor and ceiling with 5 mm noise, colour, intensity and time,
// split into `scans` posed scans (as export's scans.e57 and a TLS reference hold them).
//   e57_bench [points=2000000] [scans=8] [work_dir=/tmp/hm_e57_bench]
// Prints one Markdown table. Run by hand; results go to docs/BENCHMARKS.md.
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "formats/e57.h"
#include "formats/las.h"

namespace {

using hm::formats::PointCloud;
using hm::formats::ScalarType;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

struct Building {
  std::vector<hm::formats::E57ScanData> scans;
  PointCloud las;  // the same points in the file frame, LAS fields
};

Building MakeBuilding(size_t n, int scans) {
  std::mt19937 rng(2023);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  const Eigen::Vector3d origin(691200.0, 5334500.0, 410.0);  // UTM-like, as export writes
  const double lx = 60.0, ly = 25.0, lz = 3.0;
  Building b;
  b.scans.resize(size_t(scans));
  for (int s = 0; s < scans; ++s) {
    b.scans[size_t(s)].file_from_scan =
        Eigen::Translation3d(origin + Eigen::Vector3d(lx * (s + 0.5) / scans, ly / 2, 1.5)) *
        Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ());
  }
  b.las.position_type = ScalarType::kFloat64;
  b.las.fields.reserve(8);
  auto& red = b.las.AddField("red", ScalarType::kUInt8);
  auto& green = b.las.AddField("green", ScalarType::kUInt8);
  auto& blue = b.las.AddField("blue", ScalarType::kUInt8);
  auto& intensity = b.las.AddField("intensity", ScalarType::kUInt16);
  auto& time = b.las.AddField("gps_time", ScalarType::kFloat64);
  for (size_t i = 0; i < n; ++i) {
    const int surface = static_cast<int>(u(rng) * 14);
    Eigen::Vector3d p;
    if (surface < 2) {
      p = {lx * u(rng), ly * u(rng), surface == 0 ? 0.0 : lz};
    } else if (surface < 4) {
      p = {lx * u(rng), surface == 2 ? 0.0 : ly, lz * u(rng)};
    } else {
      p = {6.0 * (surface - 3), ly * u(rng), lz * u(rng)};
    }
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) + origin;
    const double stripe = 0.5 + 0.5 * std::sin(p.x() * 1.3 + p.y() * 0.7 + p.z() * 2.0);
    const std::array<uint8_t, 3> rgb = {
        uint8_t(60 + 150 * stripe), uint8_t(50 + 40 * surface % 200), uint8_t(40 + 15 * surface)};
    const double in = 800.0 + 150.0 * surface + 40.0 * u(rng), t = 1.0e5 + 1.0e-5 * double(i);
    const size_t s = std::min(size_t(scans) - 1, size_t((p.x() - origin.x()) / lx * scans));
    auto& scan = b.scans[s];
    scan.xyz.push_back(scan.file_from_scan.inverse() * p);
    scan.rgb.push_back(rgb);
    scan.intensity.push_back(float(in / 65535.0));
    scan.time.push_back(t);
    b.las.xyz.push_back(p);
    red.values.push_back(rgb[0]);
    green.values.push_back(rgb[1]);
    blue.values.push_back(rgb[2]);
    intensity.values.push_back(std::round(in));
    time.values.push_back(t);
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  const size_t n = argc > 1 ? std::stoul(argv[1]) : 2000000;
  const int scans = argc > 2 ? std::stoi(argv[2]) : 8;
  const std::string dir = argc > 3 ? argv[3] : "/tmp/hm_e57_bench";
  std::filesystem::create_directories(dir);
  std::printf("synthetic building: %zu points in %d scans\n\n", n, scans);
  const Building b = MakeBuilding(n, scans);

  auto t = Clock::now();
  hm::formats::E57WriteOptions o;
  o.resolution_m = 1e-4;
  {
    hm::formats::E57Writer w(dir + "/scans.e57", o);
    for (const auto& s : b.scans) w.AddScan(s);
    w.Close();
  }
  const double e57_write = Seconds(t);
  t = Clock::now();
  const hm::formats::E57Data e57 = hm::formats::ReadE57(dir + "/scans.e57");
  const double e57_read = Seconds(t);
  t = Clock::now();
  hm::formats::LasWriteOptions las_opt;
  hm::formats::WriteLas(dir + "/map.las", b.las, las_opt);
  const double las_write = Seconds(t);
  t = Clock::now();
  const hm::formats::LasData las = hm::formats::ReadLas(dir + "/map.las");
  const double las_read = Seconds(t);

  const double mp = static_cast<double>(n) / 1e6;
  std::printf("| what | time (s) | Mpoints/s | size | bits/point |\n|---|---|---|---|---|\n");
  auto row = [&](const char* what, double s, const std::string& file) {
    const double bytes = static_cast<double>(std::filesystem::file_size(dir + "/" + file));
    std::printf("| %s | %.3f | %.2f | %.1f MB | %.1f |\n", what, s, mp / s, bytes / 1e6,
                8.0 * bytes / n);
  };
  row("E57 write (E57Writer: xyz 0.1 mm ScaledInteger, intensity f32, rgb, time f64)", e57_write,
      "scans.e57");
  row("E57 read (ReadE57, every page's CRC checked, poses applied)", e57_read, "scans.e57");
  row("baseline: LAS 1.4 PDRF 7 write (LasWriter, 1 mm)", las_write, "map.las");
  row("baseline: LAS 1.4 read (ReadLas)", las_read, "map.las");
  std::printf("\npoints read back: E57 %zu, LAS %zu\n", e57.cloud.size(), las.cloud.size());
  return 0;
}
