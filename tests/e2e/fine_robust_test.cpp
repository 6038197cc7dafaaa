// Issue 6's robustness point on the tiny preset: "robust to encoder errors up to 1° and to
// station priors off by 20 cm / 3°". Each case writes a modified copy of the simulated tiny
// session of the e2e_tiny fixture (the encoder readings of scans.csv moved so that the true
// angle − reading is a chosen pattern reaching ±1°; every station.yaml moved to exactly 20 cm /
// 3° from the truth), runs ingest → coarse → fine through the binary and compares with the
// truth and with the same stage on the unmodified session (fixture e2e_fine_nominal).
//
// What the physics allows (docs/fine.md, "Observability"): scan poses are fixed by the data,
// so they must be as good as on the nominal session and agree with its solution; a station's
// heading ψ and the yaw readings share one axis, so ψ is off by the mean of its yaw-encoder
// errors (exactly known here) and only that much.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "formats/csv.h"
#include "formats/session.h"
#include "formats/stations.h"
#include "formats/yaml_util.h"
#include "stages/common/geometry.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {
namespace fs = std::filesystem;

std::string E2EDir() {
  const char* d = std::getenv("HM_E2E_DIR");
  return d ? d : "";
}
std::string Session() { return E2EDir() + "/tiny7"; }
std::string NominalWork() { return E2EDir() + "/fine7"; }

double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() / kDeg;
}
// Heading of b relative to a about map z (both bases are level within hundredths of a degree).
double HeadingDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d d = a.transpose() * b;
  return std::atan2(d(1, 0), d(0, 0)) / kDeg;
}

// A stations.yaml (truth/ or W/fine/, FRAMES.md schema): per station its base pose and per
// gimbal state the angles and the lidar pose.
struct State {
  double pitch_deg = 0, yaw_deg = 0;
  Eigen::Isometry3d map_from_lidar;
};
struct Station {
  std::string id;
  Eigen::Isometry3d map_from_base;
  std::map<int, State> states;
};
std::vector<Station> LoadStations(const std::string& path) {
  std::vector<Station> out;
  for (const formats::StationPoses& s : formats::ReadStations(path)) {
    Station st;
    st.id = s.id;
    st.map_from_base = s.map_from_base;
    for (const formats::StationStatePose& k : s.states) {
      st.states[k.state] = State{k.pitch_deg, k.yaw_deg, k.map_from_lidar};
    }
    out.push_back(st);
  }
  return out;
}

// Encoder errors (true angle − reading) [deg] per station index and state, cycled if a station
// has more states. S01: alternating signs, both axes reach ±1°. S02: a common +1° offset of
// every yaw reading (an encoder zero error: the heading must then be 1° off, no more) and a
// common +1° of every pitch reading (nearly a base tilt; the level prior separates them). The
// signs keep the readings of the 180° state within ingest's ±180°.
const std::vector<std::vector<double>> kPitchErr = {{1.0, -0.6, 0.8, -1.0, 0.5},
                                                    {1.0, 1.0, 1.0, 1.0, 1.0}};
const std::vector<std::vector<double>> kYawErr = {{-0.5, 1.0, -0.8, 0.6, -1.0},
                                                  {1.0, 1.0, 1.0, 1.0, 1.0}};
double Pattern(const std::vector<std::vector<double>>& p, size_t station, int state) {
  const auto& row = p[station % p.size()];
  return row[static_cast<size_t>(state) % row.size()];
}

// The prior's error: 20 cm horizontally (a different direction per station) and ±3° heading,
// applied in the base frame, so |Δposition| = 0.2 m and the heading error is exactly 3°.
Eigen::Isometry3d PriorOffset(size_t station) {
  const double dir = (30.0 + 135.0 * static_cast<double>(station)) * kDeg;
  Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
  d.translation() = Eigen::Vector3d(0.2 * std::cos(dir), 0.2 * std::sin(dir), 0);
  d.linear() = Eigen::AngleAxisd((station % 2 ? -3.0 : 3.0) * kDeg, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return d;
}

// A copy of the folder src at dst, files hard-linked where the file system allows (ingest
// refuses symlinks that leave the session; the 186 MB of tiny are not copied per case), except
// the relative paths in `skip`. Nothing writes into a linked file: the new files of the copy are
// written as new files (atomically, a rename).
void LinkTree(const fs::path& src, const fs::path& dst, const std::vector<std::string>& skip) {
  for (const auto& e : fs::recursive_directory_iterator(src)) {
    const fs::path rel = fs::relative(e.path(), src);
    if (std::find(skip.begin(), skip.end(), rel.string()) != skip.end()) continue;
    if (e.is_directory()) {
      fs::create_directories(dst / rel);
      continue;
    }
    std::error_code ec;
    fs::create_hard_link(e.path(), dst / rel, ec);
    if (ec) fs::copy_file(e.path(), dst / rel);
  }
}

// dst: the session src with each station's scans.csv (readings = truth − pattern when
// `encoder`) and station.yaml (truth × offset when `prior`) rewritten. The fixture itself is
// never written.
void WriteModifiedCopy(const std::string& src, const std::string& dst, bool encoder, bool prior) {
  const std::vector<Station> truth = LoadStations(src + "/truth/stations.yaml");
  std::vector<std::string> skip;
  for (const Station& s : truth) {
    skip.push_back("stations/" + s.id + "/scans.csv");
    skip.push_back("stations/" + s.id + "/station.yaml");
  }
  fs::create_directories(dst);
  LinkTree(src, dst, skip);
  for (size_t b = 0; b < truth.size(); ++b) {
    const std::string from = src + "/stations/" + truth[b].id,
                      to = dst + "/stations/" + truth[b].id;
    formats::CsvTable scans = formats::ReadCsv(from + "/scans.csv");
    const int c_state = scans.Column("state"), c_pitch = scans.Column("pitch_deg"),
              c_yaw = scans.Column("yaw_deg");
    ASSERT_TRUE(c_state >= 0 && c_pitch >= 0 && c_yaw >= 0) << from << "/scans.csv";
    for (auto& row : scans.rows) {
      const int k = std::stoi(row[static_cast<size_t>(c_state)]);
      ASSERT_TRUE(truth[b].states.count(k)) << truth[b].id << " state " << k;
      if (!encoder) continue;
      const State& t = truth[b].states.at(k);
      row[static_cast<size_t>(c_pitch)] =
          formats::FormatDouble(t.pitch_deg - Pattern(kPitchErr, b, k));
      row[static_cast<size_t>(c_yaw)] = formats::FormatDouble(t.yaw_deg - Pattern(kYawErr, b, k));
    }
    formats::WriteCsv(to + "/scans.csv", scans.header, scans.rows);
    if (prior) {
      formats::Station st;
      st.id = truth[b].id;
      st.map_from_base = truth[b].map_from_base * PriorOffset(b);
      formats::WriteStationYaml(to + "/station.yaml", st);
    } else {
      fs::copy_file(from + "/station.yaml", to + "/station.yaml");
    }
  }
}

void Hm(const std::string& args) {
  const auto r = test::RunHybridmap(args);
  ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
}

class FineRobustTiny : public ::testing::Test {
 protected:
  void SetUp() override {
    if (E2EDir().empty()) GTEST_SKIP() << "HM_E2E_DIR unset: run through ctest (fixtures)";
    ASSERT_TRUE(fs::exists(NominalWork() + "/fine/manifest.json"))
        << "the nominal fine run did not finish: see E2ESetup.FineOnTiny's output";
  }

  // The whole case: modified copy → ingest → coarse → fine, then every check.
  void Run(bool encoder, bool prior) {
    test::TempDir d("fine-robust");
    ASSERT_NO_FATAL_FAILURE(WriteModifiedCopy(Session(), d / "S", encoder, prior));
    ASSERT_NO_FATAL_FAILURE(Hm("ingest --session " + (d / "S") + " --work " + (d / "W")));
    ASSERT_NO_FATAL_FAILURE(Hm("coarse --work " + (d / "W")));
    ASSERT_NO_FATAL_FAILURE(Hm("fine --work " + (d / "W")));
    Check(d / "S", d / "W", encoder, prior);
  }

  void Check(const std::string& session, const std::string& work, bool encoder, bool prior) {
    const auto m = nlohmann::json::parse(test::ReadText(work + "/fine/manifest.json"))["metrics"];
    const auto nm =
        nlohmann::json::parse(test::ReadText(NominalWork() + "/fine/manifest.json"))["metrics"];
    EXPECT_TRUE(m["converged"].get<bool>());
    const auto& e = m["pose_errors"];
    const auto& ne = nm["pose_errors"];
    std::printf(
        "initial scans max %.3f deg / %.1f mm; fine scans max %.4f deg / %.2f mm (nominal "
        "%.4f deg / %.2f mm); edges %d, %d rejected (nominal %d, %d)\n",
        e["max_initial_scan_rot_deg"].get<double>(), e["max_initial_scan_trans_mm"].get<double>(),
        e["max_scan_rot_deg"].get<double>(), e["max_scan_trans_mm"].get<double>(),
        ne["max_scan_rot_deg"].get<double>(), ne["max_scan_trans_mm"].get<double>(),
        m["edges"].get<int>(), m["edges_rejected"].get<int>(), nm["edges"].get<int>(),
        nm["edges_rejected"].get<int>());
    // Issue 6's figures for every scan pose and station position, the same as on the nominal
    // session (tests/e2e/chain_test.cpp).
    EXPECT_LE(e["max_scan_rot_deg"].get<double>(), 0.05);
    EXPECT_LE(e["max_scan_trans_mm"].get<double>(), 5.0);
    EXPECT_LE(e["max_station_trans_mm"].get<double>(), 5.0);

    const std::vector<Station> truth = LoadStations(session + "/truth/stations.yaml");
    const std::vector<Station> got = LoadStations(work + "/fine/stations.yaml");
    const std::vector<Station> nominal = LoadStations(NominalWork() + "/fine/stations.yaml");
    ASSERT_EQ(got.size(), truth.size());
    ASSERT_EQ(nominal.size(), truth.size());
    double max_reading_err = 0;
    for (size_t b = 0; b < truth.size(); ++b) {
      const Station &t = truth[b], &g = got[b], &n = nominal[b];
      ASSERT_EQ(g.id, t.id);
      ASSERT_EQ(n.id, t.id);
      ASSERT_EQ(g.states.size(), t.states.size());
      const std::string dir = session + "/stations/" + t.id;
      if (prior) {  // the copy's prior really is 20 cm / 3° off
        const Eigen::Isometry3d p =
            formats::YamlRigid(formats::LoadYamlFile(dir + "/station.yaml")["map_from_base"],
                               dir + "/station.yaml", "map_from_base");
        EXPECT_NEAR((p.translation() - t.map_from_base.translation()).norm(), 0.2, 1e-9);
        EXPECT_NEAR(AngleDeg(p.linear(), t.map_from_base.linear()), 3.0, 1e-6);
      }
      // The readings of this session: the station's mean yaw-encoder error (true − reading).
      const formats::CsvTable readings = formats::ReadCsv(dir + "/scans.csv");
      const auto cell = [&](size_t row, const char* col) {
        return readings.rows[row][static_cast<size_t>(readings.Column(col))];
      };
      double mean_yaw_err = 0;
      for (size_t i = 0; i < readings.rows.size(); ++i) {
        const State& ts = t.states.at(std::stoi(cell(i, "state")));
        const double ey = ts.yaw_deg - std::stod(cell(i, "yaw_deg"));
        const double ep = ts.pitch_deg - std::stod(cell(i, "pitch_deg"));
        mean_yaw_err += ey / static_cast<double>(readings.rows.size());
        max_reading_err = std::max({max_reading_err, std::abs(ey), std::abs(ep)});
      }
      const double heading_err = HeadingDeg(t.map_from_base.linear(), g.map_from_base.linear());
      std::printf("%s: heading error %+.4f deg, mean yaw-encoder error %+.4f deg; %.2f mm\n",
                  t.id.c_str(), heading_err, mean_yaw_err,
                  (g.map_from_base.translation() - t.map_from_base.translation()).norm() * 1e3);
      // ψ̂ − ψ = mean(true − reading) when the scan poses are right (docs/fine.md); what is left
      // is the scans' own yaw error, bounded by the scan tolerance.
      EXPECT_NEAR(heading_err, mean_yaw_err, 0.05) << t.id;
      // The rest of the base's rotation (tilt) is held by the level prior, whatever the common
      // pitch error.
      const Eigen::Matrix3d heading =
          Eigen::AngleAxisd(heading_err * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      EXPECT_LE(AngleDeg(t.map_from_base.linear() * heading, g.map_from_base.linear()), 0.05)
          << t.id;
      double max_pitch = 0, max_yaw = 0, max_deg = 0, max_mm = 0;
      for (const auto& [k, ts] : t.states) {
        ASSERT_TRUE(g.states.count(k) && n.states.count(k)) << t.id << " state " << k;
        const State &gs = g.states.at(k), &ns = n.states.at(k);
        // Pitch is observed (the level base fixes it); yaw up to the station's common offset.
        max_pitch = std::max(max_pitch, std::abs(gs.pitch_deg - ts.pitch_deg));
        max_yaw = std::max(max_yaw, std::abs(gs.yaw_deg - ts.yaw_deg + mean_yaw_err));
        // The same data as the nominal session, only other readings and priors: the same
        // solution, to a fifth of the tolerance against truth.
        max_deg =
            std::max(max_deg, AngleDeg(gs.map_from_lidar.linear(), ns.map_from_lidar.linear()));
        max_mm = std::max(
            max_mm,
            (gs.map_from_lidar.translation() - ns.map_from_lidar.translation()).norm() * 1e3);
      }
      std::printf(
          "%s: estimated angles vs truth: pitch max %.4f deg, yaw less the mean error max %.4f "
          "deg; scans vs the nominal run max %.4f deg / %.3f mm\n",
          t.id.c_str(), max_pitch, max_yaw, max_deg, max_mm);
      EXPECT_LE(max_pitch, 0.05) << t.id;
      EXPECT_LE(max_yaw, 0.05) << t.id;
      EXPECT_LE(max_deg, 0.01) << t.id;
      EXPECT_LE(max_mm, 1.0) << t.id;
    }
    // The copy's encoder errors really reach 1° (the simulated ones are σ 0.3°).
    if (encoder) {
      EXPECT_NEAR(max_reading_err, 1.0, 1e-9);
    }
  }
};

TEST_F(FineRobustTiny, EncoderErrorsUpTo1Deg) { Run(true, false); }
TEST_F(FineRobustTiny, StationPriorsOff20cm3Deg) { Run(false, true); }
TEST_F(FineRobustTiny, EncoderAndPriorErrorsTogether) { Run(true, true); }

}  // namespace
}  // namespace hm
