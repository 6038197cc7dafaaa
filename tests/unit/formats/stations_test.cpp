// formats/stations.h (stations.yaml) and ReadImuCsv (formats/session.h): round trips, and bad
// input named by file, line and field.
#include "formats/stations.h"

#include <gtest/gtest.h>

#include <cmath>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/session.h"
#include "tests/support/test_support.h"

namespace hm::formats {
namespace {

Eigen::Isometry3d Pose(double yaw, double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

std::vector<StationPoses> Sample() {
  std::vector<StationPoses> v(2);
  v[0].id = "S01";
  v[0].map_from_base = Pose(0.3, 1.25, -2.0, 0.1);
  const std::vector<double> pitch = {0.06, -1.0 / 3, 12.5};
  for (int k = 0; k < 3; ++k) {
    v[0].states.push_back({k, pitch[size_t(k)], -90.0 + 45 * k, Pose(0.3 + k, 1, 2, 3), 0});
  }
  v[1].id = "S02";
  v[1].map_from_base = Pose(-2.0, 5.0, 6.0, 0.0);
  return v;
}

// The message of the FormatError `text` raises when parsed as stations.yaml.
std::string ErrorOf(const std::string& text, int* line = nullptr) {
  try {
    ParseStations(text, "W/fine/stations.yaml");
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "W/fine/stations.yaml");
    if (line) *line = e.line();
    return e.message();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

TEST(StationsYaml, RoundTripsExactly) {
  test::TempDir d("stations");
  const std::vector<StationPoses> in = Sample();
  WriteStations(d / "stations.yaml", in);
  const std::vector<StationPoses> out = ReadStations(d / "stations.yaml");
  ASSERT_EQ(out.size(), 2u);
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].id, in[i].id);
    EXPECT_TRUE(out[i].map_from_base.matrix() == in[i].map_from_base.matrix());
    ASSERT_EQ(out[i].states.size(), in[i].states.size());
    for (size_t k = 0; k < in[i].states.size(); ++k) {
      EXPECT_EQ(out[i].states[k].state, in[i].states[k].state);
      EXPECT_EQ(out[i].states[k].pitch_deg, in[i].states[k].pitch_deg);  // bit for bit
      EXPECT_EQ(out[i].states[k].yaw_deg, in[i].states[k].yaw_deg);
      EXPECT_TRUE(out[i].states[k].map_from_lidar.matrix() ==
                  in[i].states[k].map_from_lidar.matrix());
      EXPECT_GT(out[i].states[k].line, out[i].line);
    }
  }
  // Written again, the same bytes; numbers in their shortest form (0.06, not 0.0599...).
  EXPECT_EQ(StationsToString(out), ReadFile(d / "stations.yaml"));
  EXPECT_NE(StationsToString(out).find("pitch_deg: 0.06\n"), std::string::npos)
      << StationsToString(out);
  EXPECT_EQ(FindStation(out, "S02"), &out[1]);
  EXPECT_EQ(FindStation(out, "S03"), nullptr);
}

TEST(StationsYaml, BadInputNamesFileLineAndField) {
  const std::string good = StationsToString(Sample());
  int line = 0;
  // A state without map_from_lidar (its key misspelt): named with its path, at the state's line.
  std::string text = good;
  const size_t at = text.find("map_from_lidar:", text.find("state: 1"));
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "map_from_lidr:");
  EXPECT_EQ(ErrorOf(text, &line), "stations[0].states[1].map_from_lidar: missing");
  EXPECT_GT(line, 0);

  EXPECT_EQ(ErrorOf("stations:\n  - id: S01\n    states: []\n", &line),
            "stations[0].map_from_base: missing");
  EXPECT_EQ(line, 2);
  EXPECT_EQ(ErrorOf("{}\n"), "(top).stations: missing");
  EXPECT_EQ(ErrorOf("stations: 3\n", &line), "stations: expected a list");
  EXPECT_EQ(line, 1);
  const std::string rigid = "{matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}";
  EXPECT_EQ(ErrorOf("stations:\n  - id: A\n    map_from_base: " + rigid +
                        "\n    states:\n      - {state: 0, pitch_deg: x, yaw_deg: 0, "
                        "map_from_lidar: " +
                        rigid + "}\n",
                    &line),
            "stations[0].states[0].pitch_deg: expected a number, found 'x'");
  EXPECT_EQ(line, 5);
  EXPECT_EQ(
      ErrorOf("stations:\n  - id: A\n    map_from_base: {matrix: [1, 2]}\n    states: []\n", &line),
      "stations[0].map_from_base.matrix: expected 16 numbers, found 2");
  EXPECT_EQ(line, 3);
  const std::string twice = "stations:\n  - {id: A, map_from_base: " + rigid +
                            ", states: []}\n  - {id: A, map_from_base: " + rigid +
                            ", states: []}\n";
  EXPECT_EQ(ErrorOf(twice, &line), "stations[1].id: station A appears twice");
  EXPECT_EQ(line, 3);
  const std::string state = "{state: 2, pitch_deg: 0, yaw_deg: 0, map_from_lidar: " + rigid + "}";
  EXPECT_EQ(ErrorOf("stations:\n  - id: A\n    map_from_base: " + rigid +
                    "\n    states:\n      - " + state + "\n      - " + state + "\n"),
            "stations[0].states[1].state: state 2 of station A appears twice");
  EXPECT_NE(ErrorOf("stations: [\n", &line).find("YAML syntax error"), std::string::npos);
  EXPECT_THROW(ReadStations("/nonexistent/stations.yaml"), FormatError);
}

TEST(ImuCsv, RoundTripsWhatWriteImuCsvWrites) {
  test::TempDir d("imucsv");
  std::vector<ImuSample> in(3);
  for (size_t i = 0; i < in.size(); ++i) {
    in[i].stamp = 100.0 + 0.005 * double(i);
    in[i].gyro = Eigen::Vector3d(0.01 * double(i), -1.0 / 3, 2e-7);
    in[i].acc = Eigen::Vector3d(0.1, -0.2, 9.80665 + double(i));
  }
  WriteImuCsv(d / "imu.csv", in);
  const std::vector<ImuSample> out = ReadImuCsv(d / "imu.csv");
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_NEAR(out[i].stamp, in[i].stamp, 1e-9);  // stamps are written to the nanosecond
    EXPECT_TRUE(out[i].gyro == in[i].gyro);        // the rest exactly
    EXPECT_TRUE(out[i].acc == in[i].acc);
  }
}

TEST(ImuCsv, BadInputNamesFileLineAndColumn) {
  test::TempDir d("imucsv-bad");
  const std::string path = d / "imu.csv";
  auto error_of = [&](const std::string& text) {
    WriteFileAtomic(path, text);
    try {
      ReadImuCsv(path);
    } catch (const FormatError& e) {
      EXPECT_EQ(e.file(), path);
      return FormatError::Compose("imu.csv", e.line(), e.message());
    }
    return std::string("no error");
  };
  const std::string head = "stamp,gx,gy,gz,ax,ay,az\n";
  EXPECT_EQ(error_of(head + "1,0,0,0,0,0,9.8\n2,0,0,x,0,0,9.8\n"), "imu.csv:3: bad number in gz");
  EXPECT_EQ(error_of(head + "1,0,0,0,0,0,nan\n"), "imu.csv:2: bad number in az");
  EXPECT_EQ(error_of("stamp,gx,gy,gz,ax,ay\n1,0,0,0,0,0\n"), "imu.csv:1: no column az");
  EXPECT_EQ(error_of(head + "1,0,0,0,0,0\n"), "imu.csv:2: expected 7 cells, found 6");
  // Columns in another order read by name.
  WriteFileAtomic(path, "gx,stamp,gy,gz,ax,ay,az,temp\n0.5,7,0,0,1,2,3,20\n");
  const auto v = ReadImuCsv(path);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].stamp, 7);
  EXPECT_EQ(v[0].gyro.x(), 0.5);
  EXPECT_EQ(v[0].acc, Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace hm::formats
