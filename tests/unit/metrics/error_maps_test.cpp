// The report's accuracy tables: grid cells average the right points, the histogram counts each
// point inside the overlap once.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "stages/metrics/metrics.h"

namespace hm::metrics {
namespace {

std::vector<std::vector<double>> Rows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  return rows;
}

TEST(ErrorMaps, GridAveragesThePointsOfEachCell) {
  Points map = {{0.1, 0.1, 0}, {0.2, 0.3, 0}, {1.1, 0.1, 0}, {1.2, 0.2, 0}, {-0.1, 0.1, 0}};
  Accuracy a;
  a.point_to_plane = {0.002, -0.004, 0.010, 0.010, 0.5};
  a.inside = {1, 1, 1, 1, 0};  // the last one is outside the overlap
  const auto rows = Rows(ErrorGridCsv(map, a, 0.5));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0][0], 0.25);
  EXPECT_DOUBLE_EQ(rows[0][1], 0.25);
  EXPECT_EQ(rows[0][3], 2);
  EXPECT_NEAR(rows[0][4], -1.0, 1e-9);  // (2 − 4) / 2 mm
  EXPECT_NEAR(rows[0][5], 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(rows[1][0], 1.25);
  EXPECT_NEAR(rows[1][4], 10.0, 1e-9);
}

TEST(ErrorMaps, HistogramCountsEveryInsidePointOnceByMagnitudeTailInTheLastBin) {
  Accuracy a;
  a.point_to_plane = {-0.2, -0.0005, 0.0004, 0.0015, -0.0025, 0.0};
  a.inside = {1, 1, 1, 1, 1, 0};
  const auto rows = Rows(ErrorHistogramCsv(a, 0.003, 0.001));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows.front()[0], 0.0);
  EXPECT_DOUBLE_EQ(rows.back()[1], 3.0);
  EXPECT_EQ(rows[0][2], 2);  // |−0.5| and 0.4 mm in [0, 1)
  EXPECT_EQ(rows[1][2], 1);  // 1.5 mm in [1, 2)
  EXPECT_EQ(rows[2][2], 2);  // 2.5 mm, and 200 mm clamped into the last bin
}

}  // namespace
}  // namespace hm::metrics
