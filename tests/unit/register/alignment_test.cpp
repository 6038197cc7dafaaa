// register's closed-form parts: Umeyama, residual statistics, quantiles, voxel downsampling.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "formats/e57.h"
#include "formats/error.h"
#include "formats/ply.h"
#include "stages/common/geometry.h"
#include "stages/common/gicp.h"
#include "stages/register/register.h"
#include "stages/register/tls_input.h"

namespace hm::reg {
namespace {

TEST(Umeyama, RecoversAKnownTransformFromNoisyPairs) {
  const Isometry3d truth =
      MakeIsometry(Eigen::Vector3d(0.01, -0.02, 2.5), Eigen::Vector3d(-8, 27, 3));
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 0.001);
  Points map, tls;
  for (const auto& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 0, 0.5),
                        Eigen::Vector3d(0, 7, 2.5), Eigen::Vector3d(4, 6, 0)}) {
    map.push_back(p);
    tls.push_back(truth * p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  const Isometry3d T = UmeyamaRigid(map, tls);
  EXPECT_LT(TranslationDistance(T, truth), 0.003);
  EXPECT_LT(RotationAngle(T, truth), 0.001);
}

TEST(Umeyama, RejectsTooFewOrCollinearPairs) {
  Points a = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(UmeyamaRigid(a, a), DataError);
  a.push_back({2, 0, 0});
  EXPECT_THROW(UmeyamaRigid(a, a), DataError);
}

TEST(Residuals, StatisticsOverTheOverlappingPointsOnly) {
  const ResidualStats r = Residuals({0.001, 0.002, 0.003, 0.004, 5.0}, 0.1);
  EXPECT_EQ(r.points, 5u);
  EXPECT_EQ(r.overlapping, 4u);
  EXPECT_DOUBLE_EQ(r.overlap, 0.8);
  EXPECT_NEAR(r.mean_m, 0.0025, 1e-12);
  EXPECT_NEAR(r.median_m, 0.0025, 1e-12);
  EXPECT_NEAR(r.rmse_m, std::sqrt(30e-6 / 4), 1e-12);
  EXPECT_NEAR(r.max_m, 0.004, 1e-12);
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2}, 0.25), 1.5);
}

TEST(NearestDistances, FarAwayCoordinatesKeepMicrometres) {
  // A grid 10 km from the origin: float would quantize to ~1 mm there.
  Points target;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) target.push_back({1e4 + 0.1 * i, 2e4 + 0.1 * j, 50});
  }
  const Points source = {{1e4 + 0.5, 2e4 + 0.5, 50.000123}};
  const auto d = NearestDistances(target, source, 1);
  EXPECT_NEAR(d[0], 0.000123, 1e-7);
}

TEST(NearestDistances, BeyondTheBoundIsInfinite) {
  const Points target = {{0, 0, 0}, {1, 0, 0}};
  const Points source = {{0.02, 0, 0}, {5, 0, 0}};
  const auto d = NearestDistances(target, source, 1, 0.05);
  EXPECT_NEAR(d[0], 0.02, 1e-12);
  EXPECT_TRUE(std::isinf(d[1]));
  EXPECT_NEAR(NearestDistances(target, source, 1)[1], 4.0, 1e-12);  // unbounded by default
}

TEST(Downsample, OneCentroidPerVoxel) {
  const Points p = {{0.01, 0.01, 0.01}, {0.03, 0.03, 0.03}, {0.51, 0.01, 0.01}};
  const Points d = Downsample(p, 0.1);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0].x(), 0.02, 1e-12);
  EXPECT_NEAR(d[1].x(), 0.51, 1e-12);
}

// Mean height of the voxel centroids of a noisy horizontal plane (1 cm noise, 3 cm voxels) at
// true height z0; an anchor point far below fixes where the grid's layers fall (lo), so that the
// plane crosses its voxels a quarter of a voxel above a layer boundary.
double MeanCentroidHeight(const Eigen::Matrix3d& grid, double z0) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  std::normal_distribution<double> n(0.0, 0.01);
  Points p = {{0, 0, -0.1}};
  for (int i = 0; i < 200000; ++i) p.push_back({u(rng), u(rng), z0 + n(rng)});
  double sum = 0;
  int k = 0;
  for (const auto& c : Downsample(p, 0.03, grid)) {
    if (std::abs(c.z() - z0) > 0.05) continue;  // the anchor
    sum += c.z();
    ++k;
  }
  return sum / k;
}

// docs/register.md "Where the demo's 5 mm came from": a grid parallel to a noisy plane shifts
// its centroids as a whole; an oblique grid does not.
TEST(Downsample, ObliqueGridDoesNotShiftANoisyPlane) {
  const double z0 = -0.1 + 3 * 0.03 + 0.0075;
  const double parallel = MeanCentroidHeight(Eigen::Matrix3d::Identity(), z0) - z0;
  const double oblique = MeanCentroidHeight(ObliqueGrid(), z0) - z0;
  EXPECT_GT(std::abs(parallel), 1e-3) << parallel;  // the effect the oblique grid removes
  EXPECT_LT(std::abs(oblique), 2e-4) << oblique;
  EXPECT_TRUE(ObliqueGrid().isUnitary(1e-12));
}

TEST(TlsInput, ControlPointsAndScansFromTlsYaml) {
  const std::string dir = testing::TempDir() + "/tls_input_test";
  std::filesystem::create_directories(dir);
  const Isometry3d truth = MakeIsometry(Eigen::Vector3d(0, 0, 0.7), Eigen::Vector3d(3, -2, 0.5));
  const Points map = {{0, 0, 0}, {4, 0, 1}, {0, 5, 2}, {3, 3, 0}};
  std::ofstream y(dir + "/tls.yaml");
  y << "scans:\n  - {file: s.ply, format: ply}\n  - {file: s.e57, format: e57}\ncontrol_points:\n";
  for (const auto& p : map) {
    const Eigen::Vector3d q = truth * p;
    y << "  - {map: [" << p.x() << ", " << p.y() << ", " << p.z() << "], tls: [" << q.x() << ", "
      << q.y() << ", " << q.z() << "]}\n";
  }
  y.close();
  formats::PointCloud c;
  c.xyz = {{1, 2, 3}, {4, 5, 6}};
  formats::WritePly(dir + "/s.ply", c);
  formats::IndexedTls tls;
  tls.present = true;
  tls.yaml_path = dir + "/tls.yaml";
  tls.scan_paths = {dir + "/s.ply"};
  tls.scan_formats = {"ply"};
  const TlsReference ref = ReadTlsReference(tls);
  EXPECT_EQ(ref.points.size(), 2u);
  EXPECT_FALSE(ref.guess_tls_from_map.has_value());
  ASSERT_EQ(ref.cp_map.size(), 4u);
  const Isometry3d T = UmeyamaRigid(ref.cp_map, ref.cp_tls);
  EXPECT_LT(TranslationDistance(T, truth), 1e-4);  // the YAML holds 6 significant digits
  // An E57 scan: its data3D pose applied; a broken one is a clear error naming the file.
  formats::E57WriteOptions eo;
  eo.resolution_m = 1e-4;
  formats::E57ScanData scan;
  scan.xyz = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  scan.file_from_scan = MakeIsometry(Eigen::Vector3d(0, 0, M_PI / 2), Eigen::Vector3d(10, 0, 0));
  {
    formats::E57Writer w(dir + "/s.e57", eo);
    w.AddScan(scan);
    w.Close();
  }
  tls.scan_paths.push_back(dir + "/s.e57");
  tls.scan_formats.push_back("e57");
  const TlsReference with_e57 = ReadTlsReference(tls);
  ASSERT_EQ(with_e57.points.size(), 5u);
  EXPECT_EQ(with_e57.scan_points[1], 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((with_e57.points[2 + i] - scan.file_from_scan * scan.xyz[i]).norm(), 1e-4);
  }
  std::ofstream(dir + "/s.e57", std::ios::binary | std::ios::trunc) << std::string(1024, 'x');
  try {
    ReadTlsReference(tls);
    ADD_FAILURE() << "broken E57 accepted";
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("s.e57: page 0 (bytes 0..1023): CRC-32C mismatch"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hm::reg
