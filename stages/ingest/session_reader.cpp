// Reads a raw session folder and validates everything in it (docs/session-format.md). Every
// problem is reported with its file (relative to the session) and line; nothing is written.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "formats/error.h"
#include "formats/image_header.h"
#include "formats/yaml_util.h"
#include "stages/common/logging.h"
#include "stages/ingest/reader_util.h"

namespace hm::ingest {
namespace fs = std::filesystem;
using namespace internal;  // NOLINT: the reader's own helpers

namespace {

// One cloud to parse in the parallel pass.
struct CloudJob {
  std::string abs, where;
  int line = 0;
  double t_min = 0, t_max = 0;
  double stamp = 0;  // the frame's stamp [s] (for absolute per-point times)
  CloudStats stats;
  std::vector<std::string> problems;
  std::string mapped;  // fields mapped from another tool's layout
};

void RunCloudJobs(const Ctx& c, std::vector<CloudJob>* jobs, spdlog::logger* log,
                  const std::string& what, SessionReadResult* r) {
  Progress progress(log, what, jobs->size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i < long(jobs->size()); ++i) {
    CloudJob& j = (*jobs)[i];
    j.stats = CheckPcd(c, j.abs, j.t_min, j.t_max, &j.problems, j.stamp, true, &j.mapped);
  }
  progress.Tick(jobs->size());
  for (const CloudJob& j : *jobs) {
    for (const auto& p : j.problems) c.rep->Add(j.where, 0, p);
    if (!j.mapped.empty()) r->mapped.push_back({j.abs, j.stamp, j.mapped});
  }
}

std::string Rel(const Ctx& c, const std::string& abs) { return fs::relative(abs, c.root).string(); }

void ReadFrames(const Ctx& c, SessionReadResult* r, spdlog::logger* log) {
  const std::string where = "lidar/frames.csv";
  formats::CsvTable t;
  if (!LoadCsv(c, where, true, &t) || !CheckHeader(c, t, where, {"id", "stamp", "file"})) return;
  if (t.rows.empty()) c.rep->Add(where, 0, "no frames");
  std::vector<double> stamps;
  std::vector<size_t> rows;
  std::set<long long> ids;
  std::vector<CloudJob> jobs;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    bool ok = true;
    long long id = Int64Cell(c, t, i, 0, where, &ok);
    double stamp = Cell(c, t, i, 1, where, &ok);
    if (ok && !ids.insert(id).second) {
      c.rep->Add(where, t.lines[i], "duplicate frame id " + std::to_string(id));
    }
    if (ok) {  // rows that failed to parse are already reported; order is checked on the rest
      stamps.push_back(stamp);
      rows.push_back(i);
    }
    std::string abs = SafePath(c, "lidar/frames", t.rows[i][2], where, t.lines[i]);
    if (!ok || abs.empty()) continue;
    r->index.frames.push_back({id, stamp, abs, 0, 0, 0});
    jobs.push_back({abs,
                    Rel(c, abs),
                    t.lines[i],
                    -c.opt->point_time_slack_s,
                    c.opt->max_point_time_s,
                    stamp,
                    {},
                    {},
                    {}});
  }
  ReportRowProblems(c, t, where, rows, CheckStamps(stamps));
  ReportRowProblems(c, t, where, rows, CheckGaps(stamps, c.opt->max_frame_gap_s));
  RunCloudJobs(c, &jobs, log, "frames", r);
  double pts = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    auto& f = r->index.frames[i];
    f.points = (long long)jobs[i].stats.points;
    f.t_min = jobs[i].stats.t_min;
    f.t_max = jobs[i].stats.t_max;
    pts += double(f.points);
  }
  nlohmann::json& s = r->summary["lidar"];
  s["frames"] = r->index.frames.size();
  s["points_total"] = pts;
  s["points_per_frame_mean"] = jobs.empty() ? 0.0 : pts / double(jobs.size());
  s["period_median_s"] = MedianPeriod(stamps);
  if (!r->index.frames.empty()) {
    s["stamp_first"] = r->index.frames.front().stamp;
    s["stamp_last"] = r->index.frames.back().stamp;
  }
}

void ReadImu(const Ctx& c, SessionReadResult* r) {
  const std::string where = "imu.csv";
  formats::CsvTable t;
  if (!LoadCsv(c, where, true, &t) ||
      !CheckHeader(c, t, where, {"stamp", "gx", "gy", "gz", "ax", "ay", "az"})) {
    return;
  }
  std::vector<double> stamps;
  std::vector<size_t> rows;
  std::vector<Eigen::Vector3d> acc;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    bool ok = true;
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = Cell(c, t, i, k, where, &ok);
    if (!ok) continue;
    stamps.push_back(v[0]);
    rows.push_back(i);
    formats::ImuSample smp;
    smp.stamp = v[0];
    smp.gyro = Eigen::Vector3d(v[1], v[2], v[3]);
    smp.acc = Eigen::Vector3d(v[4], v[5], v[6]);
    r->imu.push_back(smp);
    acc.push_back(smp.acc);
  }
  if (t.rows.empty()) {
    c.rep->Add(where, 0, "no IMU samples");
    return;
  }
  ReportRowProblems(c, t, where, rows, CheckStamps(stamps));
  ReportRowProblems(c, t, where, rows, CheckGaps(stamps, c.opt->max_imu_gap_s));
  const double period = MedianPeriod(stamps);
  const double rate = period > 0 ? 1.0 / period : 0.0;
  if (rate < c.opt->min_imu_rate_hz) {
    c.rep->Add(where, 0,
               "median IMU rate " + std::to_string(rate) + " Hz is below " +
                   std::to_string(c.opt->min_imu_rate_hz) + " Hz");
  }
  ImuUnitVerdict u = CheckImuUnit(acc, r->meta.imu.acc_unit, c.opt->acc_unit_tolerance);
  if (!u.ok) c.rep->Add(where, 0, u.message);
  nlohmann::json& s = r->summary["imu"];
  s["samples"] = r->imu.size();
  s["rate_hz"] = rate;
  s["median_acc_norm_mps2"] = u.g_measured_mps2;
  if (!r->imu.empty()) {
    s["stamp_first"] = r->imu.front().stamp;
    s["stamp_last"] = r->imu.back().stamp;
  }
}

void ReadCamera(const Ctx& c, SessionReadResult* r) {
  const std::string where = "camera/images.csv";
  formats::CsvTable t;
  if (!LoadCsv(c, where, false, &t)) {
    r->summary["camera"]["images"] = 0;
    return;
  }
  if (!CheckHeader(c, t, where, {"stamp", "file", "exposure_us"})) return;
  std::vector<double> stamps;
  std::vector<size_t> rows;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    bool ok = true;
    double stamp = Cell(c, t, i, 0, where, &ok);
    double exposure = Cell(c, t, i, 2, where, &ok);
    if (ok && exposure <= 0) {
      c.rep->Add(where, t.lines[i], "exposure_us must be > 0");
      ok = false;
    }
    if (ok) {
      stamps.push_back(stamp);
      rows.push_back(i);
    }
    std::string abs = SafePath(c, "camera", t.rows[i][1], where, t.lines[i]);
    if (!ok || abs.empty()) continue;
    CheckImage(c, abs, r->meta.camera.image, where, t.lines[i]);
    r->index.images.push_back({stamp, abs, exposure});
  }
  ReportRowProblems(c, t, where, rows, CheckStamps(stamps));
  r->summary["camera"]["images"] = r->index.images.size();
  if (!r->index.images.empty()) {
    r->summary["camera"]["stamp_first"] = r->index.images.front().stamp;
    r->summary["camera"]["stamp_last"] = r->index.images.back().stamp;
  }
}

}  // namespace

// Defined in station_reader.cpp.
void ReadStations(const Ctx& c, SessionReadResult* r, spdlog::logger* log);
void ReadTls(const Ctx& c, SessionReadResult* r);

SessionReadResult ReadSession(const std::string& root, const IngestOptions& opt,
                              formats::Diagnostics* diag, spdlog::logger* log) {
  SessionReadResult r;
  std::error_code ec;
  fs::path canon = fs::canonical(root, ec);
  if (ec || !fs::is_directory(canon)) {
    diag->Add(root, 0, "session folder does not exist or is not a directory");
    return r;
  }
  Reporter rep(diag, opt.max_problems_per_file);
  Ctx c{canon, &rep, &opt, &r.files};
  r.index.session_root = canon.string();
  const fs::path yaml = canon / "session.yaml";
  if (!fs::exists(yaml)) {
    rep.Add("session.yaml", 0, "missing file (every session needs one)");
    return r;
  }
  r.files.push_back(yaml.string());
  try {
    formats::Diagnostics yd;
    r.meta =
        formats::SessionMetaFromYaml(formats::LoadYamlFile(yaml.string()), "session.yaml", &yd);
    for (const auto& p : yd.problems()) rep.Add(p.file, p.line, p.message);
    if (!yd.ok() && r.meta.format_version != 1) return r;
  } catch (const formats::FormatError& e) {
    rep.Add("session.yaml", e.line(), e.message());
    return r;
  } catch (const YAML::Exception& e) {  // a structure the field readers did not expect
    rep.Add("session.yaml", e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed YAML: " + e.msg);
    return r;
  }
  log->info("session '{}' at {}", r.meta.session_id, canon.string());
  ReadFrames(c, &r, log);
  ReadImu(c, &r);
  ReadCamera(c, &r);
  ReadStations(c, &r, log);
  ReadTls(c, &r);
  r.index.has_truth = fs::is_directory(canon / "truth");
  if (r.index.has_truth) r.index.truth_dir = (canon / "truth").string();
  // Clock offsets between sensors: where each stream starts relative to the LiDAR.
  nlohmann::json& s = r.summary;
  if (s["lidar"].contains("stamp_first") && s["imu"].contains("stamp_first")) {
    const double l0 = s["lidar"]["stamp_first"], l1 = s["lidar"]["stamp_last"];
    const double i0 = s["imu"]["stamp_first"], i1 = s["imu"]["stamp_last"];
    s["clock"]["imu_start_minus_lidar_start_s"] = i0 - l0;
    s["clock"]["imu_end_minus_lidar_end_s"] = i1 - l1;
    if (i1 < l0 || i0 > l1) rep.Add("imu.csv", 0, "IMU stamps do not overlap the LiDAR frames");
    if (s["camera"].contains("stamp_first")) {
      s["clock"]["camera_start_minus_lidar_start_s"] = double(s["camera"]["stamp_first"]) - l0;
    }
  }
  return r;
}

}  // namespace hm::ingest
