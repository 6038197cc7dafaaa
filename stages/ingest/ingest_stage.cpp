// The ingest stage adapter: options, the run function, and what it writes to W/ingest/.
#include <algorithm>
#include <filesystem>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "stages/common/geometry.h"
#include "stages/ingest/ingest.h"

namespace hm::ingest {
namespace fs = std::filesystem;

void IngestOptions::Bind(OptionBinder& b) {
  b.Double("max_imu_gap_s", &max_imu_gap_s, "s", "Largest allowed gap between IMU samples", 0, 10);
  b.Double("min_imu_rate_hz", &min_imu_rate_hz, "Hz", "Lowest acceptable median IMU rate", 0,
           10000);
  b.Double("acc_unit_tolerance", &acc_unit_tolerance, "",
           "Allowed relative deviation of the median |acc| from 1 g (unit check)", 0.01, 0.5);
  b.Double("max_frame_gap_s", &max_frame_gap_s, "s", "Largest allowed gap between LiDAR frames", 0,
           60);
  b.Double("max_point_time_s", &max_point_time_s, "s",
           "Largest per-point t in a mobile-run frame (t is relative to the frame stamp)", 0, 10);
  b.Double("point_time_slack_s", &point_time_slack_s, "s",
           "Tolerance on per-point t below 0 and above the scan span", 0, 1);
  b.Int("min_points_per_cloud", &min_points_per_cloud, "points",
        "A frame or scan with fewer points is a problem", 1, 100000000);
  b.Int("max_problems_per_file", &max_problems_per_file, "", "Problems listed per file at most", 1,
        100000);
  b.Bool("check_images", &check_images, "Read every image header (size, bit depth)");
}

bool IngestOptions::Check(std::string* why) const {
  if (max_point_time_s <= point_time_slack_s) {
    *why = "max_point_time_s must exceed point_time_slack_s";
    return false;
  }
  return true;
}

namespace {

// Raw input is never written to: a work dir inside the session is refused before W exists.
std::string Preflight(const StageInvocation& inv) {
  auto it = inv.flags.find("session");
  if (it == inv.flags.end()) return "";
  std::error_code ec;
  const std::string sroot = fs::weakly_canonical(it->second, ec).string() + "/";
  const std::string work = fs::weakly_canonical(inv.work_dir, ec).string() + "/";
  if (work.compare(0, sroot.size(), sroot) == 0) {
    return "the work dir must not be inside the session folder " + it->second +
           " (raw input is never written to)";
  }
  return "";
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& opt = static_cast<const IngestOptions&>(base);
  const std::string session = ctx.Flag("session");
  formats::Diagnostics diag;
  SessionReadResult r = ReadSession(session, opt, &diag, &ctx.log());
  if (!diag.ok()) {
    for (const auto& p : diag.problems()) {
      ctx.log().error("{}",
                      formats::FormatError::Compose(session + "/" + p.file, p.line, p.message));
    }
    // The first problem goes into the message too: it is what status.json and the nightly
    // summary show an operator.
    const auto& first = diag.problems().front();
    throw DataError(
        "ingest: " + std::to_string(diag.size()) + " problem(s) in session " + session +
        "; first: " +
        formats::FormatError::Compose(session + "/" + first.file, first.line, first.message));
  }
  WriteMappedClouds(session, &r, ctx);
  // The canonical copy: session.yaml with every key explicit, the IMU in SI units, the index.
  r.index.session_yaml = fs::absolute(ctx.StagePath("session.yaml")).string();
  r.index.imu_csv = fs::absolute(ctx.StagePath("imu.csv")).string();
  formats::WriteSessionYaml(ctx.StagePath("session.yaml"), r.meta);
  const double acc_scale = r.meta.imu.acc_unit == "g" ? kStandardGravity : 1.0;
  std::vector<formats::ImuSample> imu_si = r.imu;
  for (auto& s : imu_si) s.acc *= acc_scale;
  formats::WriteImuCsv(ctx.StagePath("imu.csv"), imu_si);
  formats::WriteSessionIndex(ctx.StagePath("index.json"), r.index);
  formats::WriteFileAtomic(ctx.StagePath("summary.json"), r.summary.dump(2) + "\n");
  for (const char* f : {"session.yaml", "imu.csv", "index.json", "summary.json"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
  std::sort(r.files.begin(), r.files.end());
  for (const auto& f : r.files) ctx.AddInput(f);
  ctx.metrics() = r.summary;
  ctx.metrics()["session_id"] = r.meta.session_id;
  ctx.metrics()["has_truth"] = r.index.has_truth;
  ctx.log().info("session '{}' valid: {} frames, {} IMU samples, {} images, {} stations",
                 r.meta.session_id, r.index.frames.size(), r.imu.size(), r.index.images.size(),
                 r.index.stations.size());
}

}  // namespace

const StageDef& IngestStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "ingest";
    d.info.summary = "Validate a raw session folder and write its canonical working copy";
    d.info.doc =
        "Checks every file of the session (docs/session-format.md) and reports every problem "
        "with its file and line, then exits 1; never writes inside the session. On success "
        "writes W/ingest/: session.yaml (canonical), imu.csv (accelerations in m/s^2), "
        "index.json (frames, images, stations, TLS scans with time ranges and counts), "
        "summary.json (points per frame, IMU rate, gaps, clock offsets) and manifest.json.";
    d.info.version = 1;
    d.flags.push_back({"session", "Raw session folder to ingest (read only)", true});
    d.make_options = [] { return std::make_unique<IngestOptions>(); };
    d.run = Run;
    d.preflight = Preflight;
    return d;
  }();
  return def;
}

}  // namespace hm::ingest
