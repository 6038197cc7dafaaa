// Benchmark of the export formats on a synthetic building map (walls, floor and ceiling
// sampled with 5 mm noise, colour and intensity per surface, a frame id per 20 000 points), or
// on a real cloud given as a LAS/LAZ file (e.g. a demo's W/export/map.laz).
//   las_bench [points=2000000 | FILE.las | FILE.laz] [work_dir=/tmp/hm_las_bench]
// Prints one Markdown table: LAS and LAZ writer and reader throughput beside binary PLY (our
// writer) as the baseline, and Draco at a 1 mm bound beside the Debian draco_encoder CLI at
// the same quantization and compression level; then whether laz-perf (node, tests/support)
// decodes map.laz to map.las's records. Run by hand; results go to docs/BENCHMARKS.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <random>
#include <string>

#include "formats/draco_io.h"
#include "formats/las.h"
#include "formats/laz.h"
#include "formats/ply.h"

namespace {

using hm::formats::PointCloud;
using hm::formats::ScalarType;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

// Processor time of all threads since `c` [s]: with the machine shared, wall time measures the
// load as much as the code; CPU time / cores is what an idle machine would take.
double CpuSeconds(std::clock_t c) { return double(std::clock() - c) / CLOCKS_PER_SEC; }

PointCloud MakeBuilding(size_t n) {
  std::mt19937 rng(2023);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  const Eigen::Vector3d origin(691200.0, 5334500.0, 410.0);  // UTM-like, as export writes
  const double lx = 60.0, ly = 25.0, lz = 3.0;
  PointCloud c;
  c.position_type = ScalarType::kFloat64;
  c.fields.reserve(16);  // references to fields are held below
  c.xyz.reserve(n);
  auto& red = c.AddField("red", ScalarType::kUInt8);
  auto& green = c.AddField("green", ScalarType::kUInt8);
  auto& blue = c.AddField("blue", ScalarType::kUInt8);
  auto& intensity = c.AddField("intensity", ScalarType::kUInt16);
  auto& time = c.AddField("gps_time", ScalarType::kFloat64);
  auto& source = c.AddField("point_source_id", ScalarType::kUInt16);
  for (size_t i = 0; i < n; ++i) {
    // Surface 0 floor, 1 ceiling, 2-3 long walls, 4-13 cross walls every 6 m.
    const int surface = static_cast<int>(u(rng) * 14);
    Eigen::Vector3d p;
    if (surface < 2) {
      p = {lx * u(rng), ly * u(rng), surface == 0 ? 0.0 : lz};
    } else if (surface < 4) {
      p = {lx * u(rng), surface == 2 ? 0.0 : ly, lz * u(rng)};
    } else {
      p = {6.0 * (surface - 3), ly * u(rng), lz * u(rng)};
    }
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    c.xyz.push_back(origin + p);
    const double stripe = 0.5 + 0.5 * std::sin(p.x() * 1.3 + p.y() * 0.7 + p.z() * 2.0);
    red.values.push_back(std::round(60 + 150 * stripe + 10 * u(rng)));
    green.values.push_back(std::round(50 + 120 * stripe * (surface % 3) / 2.0 + 10 * u(rng)));
    blue.values.push_back(std::round(40 + 15 * surface + 10 * u(rng)));
    intensity.values.push_back(std::round(800.0 + 150.0 * surface + 40.0 * u(rng)));
    time.values.push_back(1.0e5 + 1.0e-5 * static_cast<double>(i));
    source.values.push_back(static_cast<double>(i / 20000));
  }
  return c;
}

// Positions relative to `offset` as float and 8-bit colour: what draco_encoder reads.
PointCloud PlyForCli(const PointCloud& c, const Eigen::Vector3d& offset) {
  PointCloud p;
  p.position_type = ScalarType::kFloat32;
  for (const auto& x : c.xyz) p.xyz.push_back(x - offset);
  for (const char* name : {"red", "green", "blue"}) {
    hm::formats::ScalarField f = *c.Find(name);
    if (f.type == ScalarType::kUInt16) {  // a LAS input: 16-bit colour, the CLI wants uint8
      for (double& v : f.values) v = std::round(v / 257.0);
      f.type = ScalarType::kUInt8;
    }
    p.fields.push_back(std::move(f));
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string input = argc > 1 ? argv[1] : "2000000";
  const std::string dir = argc > 2 ? argv[2] : "/tmp/hm_las_bench";
  std::filesystem::create_directories(dir);
  const bool from_file = input.find_first_not_of("0123456789") != std::string::npos;
  hm::formats::LasWriteOptions las_opt;
  PointCloud cloud;
  if (from_file) {
    hm::formats::LasData in = hm::formats::ReadLas(input);
    cloud = std::move(in.cloud);
    las_opt.offset = in.header.offset;
    las_opt.scale = in.header.scale.x();
    las_opt.wkt = in.header.wkt;
    std::printf("%s: %zu points\n\n", input.c_str(), cloud.size());
  } else {
    cloud = MakeBuilding(std::stoul(input));
    std::printf("synthetic building: %zu points\n\n", cloud.size());
  }
  const size_t n = cloud.size();

  auto t = Clock::now();
  {
    hm::formats::LasWriter w(dir + "/map.las", las_opt);
    w.Write(cloud);
    w.Close();
  }
  const double las_write = Seconds(t);
  t = Clock::now();
  hm::formats::LasData back = hm::formats::ReadLas(dir + "/map.las");
  const double las_read = Seconds(t);
  std::clock_t c = std::clock();
  t = Clock::now();
  hm::formats::WriteLaz(dir + "/map.laz", cloud, las_opt, 50000);
  const double laz_write = Seconds(t), laz_write_cpu = CpuSeconds(c);
  c = std::clock();
  t = Clock::now();
  hm::formats::LasData back_laz = hm::formats::ReadLaz(dir + "/map.laz");
  const double laz_read = Seconds(t), laz_read_cpu = CpuSeconds(c);
  back_laz = hm::formats::LasData();
  t = Clock::now();
  hm::formats::WritePly(dir + "/map.ply", cloud);
  const double ply_write = Seconds(t);

  hm::formats::DracoWriteOptions full;
  full.max_position_error = 0.001;
  t = Clock::now();
  hm::formats::DracoSummary d_full = hm::formats::WriteDraco(dir + "/map.drc", cloud, full);
  const double drc_full = Seconds(t);
  PointCloud pos_rgb;
  pos_rgb.position_type = ScalarType::kFloat64;
  pos_rgb.xyz = cloud.xyz;
  for (const char* name : {"red", "green", "blue"}) pos_rgb.fields.push_back(*cloud.Find(name));
  t = Clock::now();
  hm::formats::DracoSummary d_rgb = hm::formats::WriteDraco(dir + "/rgb.drc", pos_rgb, full);
  const double drc_rgb = Seconds(t);

  PointCloud pos_rgb_i = pos_rgb;
  pos_rgb_i.fields.push_back(*cloud.Find("intensity"));
  t = Clock::now();
  hm::formats::WriteDraco(dir + "/rgbi.drc", pos_rgb_i, full);
  const double drc_rgbi = Seconds(t);

  hm::formats::WritePly(dir + "/cli_in.ply", PlyForCli(cloud, d_rgb.offset));
  const std::string cmd = "draco_encoder -point_cloud -i " + dir + "/cli_in.ply -o " + dir +
                          "/cli.drc -qp " + std::to_string(d_rgb.position_bits) + " -cl " +
                          std::to_string(full.compression_level) + " > /dev/null";
  t = Clock::now();
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "draco_encoder failed (Debian package draco)\n");
    return 1;
  }
  const double cli = Seconds(t);
  const double cli_bits = 8.0 * std::filesystem::file_size(dir + "/cli.drc") / n;

  const double mp = static_cast<double>(n) / 1e6;
  std::printf("| what | time (s) | Mpoints/s | size | bits/point |\n|---|---|---|---|---|\n");
  auto row = [&](const char* what, double s, const std::string& file) {
    const double bytes = static_cast<double>(std::filesystem::file_size(dir + "/" + file));
    std::printf("| %s | %.3f | %.2f | %.1f MB | %.1f |\n", what, s, mp / s, bytes / 1e6,
                8.0 * bytes / n);
  };
  row("LAS 1.4 PDRF 7 write (LasWriter)", las_write, "map.las");
  row("LAS 1.4 read (ReadLas)", las_read, "map.las");
  row("LAZ (LASzip 3) PDRF 7 write, chunks of 50 000 (LasWriter)", laz_write, "map.laz");
  row("LAZ read (ReadLaz)", laz_read, "map.laz");
  row("baseline: binary PLY write (WritePly, same fields)", ply_write, "map.ply");
  row("Draco write, xyz+rgb+intensity+time+source, 1 mm", drc_full, "map.drc");
  row("Draco write, xyz+rgb+intensity, 1 mm", drc_rgbi, "rgbi.drc");
  row("Draco write, xyz+rgb, 1 mm", drc_rgb, "rgb.drc");
  std::printf(
      "| baseline: draco_encoder -qp %d -cl %d, xyz+rgb (incl. PLY parse) | %.3f | %.2f "
      "| %.1f MB | %.1f |\n",
      d_rgb.position_bits, full.compression_level, cli, mp / cli,
      std::filesystem::file_size(dir + "/cli.drc") / 1e6, cli_bits);
  std::printf("\nDraco position bits %d, guaranteed error bound %.6f m; LAS points read %zu\n",
              d_full.position_bits, d_full.position_error_bound, back.cloud.size());
  std::printf("LAZ CPU time: write %.3f s (%.2f Mpoints per CPU-second), read %.3f s (%.2f)\n",
              laz_write_cpu, mp / laz_write_cpu, laz_read_cpu, mp / laz_read_cpu);
  std::printf("LAZ size %.1f %% of LAS\n", 100.0 * std::filesystem::file_size(dir + "/map.laz") /
                                               std::filesystem::file_size(dir + "/map.las"));
  // The reference decoder, when tests/support's node modules are installed.
  const std::string check = std::string(HM_SOURCE_DIR) + "/tests/support/laz_check.mjs";
  const std::string node = "node " + check + " " + dir + "/map.laz " + dir + "/map.las";
  std::printf("laz-perf (%s):\n", node.c_str());
  std::fflush(stdout);
  const int rc = std::system((node + " | cut -c1-300").c_str());
  return rc == 0 ? 0 : 1;
}
