// Stations (stations/<sid>/) and TLS reference scans (tls/) of a raw session.
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "formats/e57.h"
#include "formats/error.h"
#include "formats/image_header.h"
#include "formats/las.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/ptx.h"
#include "formats/yaml_util.h"
#include "stages/common/logging.h"
#include "stages/ingest/reader_util.h"

namespace hm::ingest {
namespace fs = std::filesystem;
using namespace internal;  // NOLINT: the reader's own helpers

namespace {

void ReadStationPose(const Ctx& c, const std::string& sid, formats::IndexedStation* st) {
  const std::string where = "stations/" + sid + "/station.yaml";
  const fs::path p = c.root / where;
  if (!fs::exists(p)) return;  // the contract allows a station without a prior pose
  c.files->push_back(p.string());
  try {
    YAML::Node n = formats::LoadYamlFile(p.string());
    const std::string id = formats::YamlString(n["id"], where, "id");
    if (id != sid)
      c.rep->Add(where, formats::YamlLine(n["id"]),
                 "id '" + id + "' differs from folder name '" + sid + "'");
    st->map_from_base = formats::YamlRigid(n["map_from_base"], where, "map_from_base");
    st->has_pose = true;
  } catch (const formats::FormatError& e) {
    c.rep->Add(where, e.line(), e.message());
  } catch (const YAML::Exception& e) {  // e.g. a scalar where a map is expected
    c.rep->Add(where, e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed YAML: " + e.msg);
  }
}

void ReadScans(const Ctx& c, const std::string& sid, formats::IndexedStation* st,
               std::set<int>* states, spdlog::logger* log, SessionReadResult* r) {
  const std::string where = "stations/" + sid + "/scans.csv";
  formats::CsvTable t;
  if (!LoadCsv(c, where, true, &t) ||
      !CheckHeader(c, t, where,
                   {"state", "pitch_deg", "yaw_deg", "stamp_start", "stamp_end", "file"})) {
    return;
  }
  if (t.rows.empty()) c.rep->Add(where, 0, "no gimbal states");
  struct Job {
    std::string abs;
    int line;
    double span, stamp;
    CloudStats stats;
    std::vector<std::string> problems;
    std::string mapped;
  };
  std::vector<Job> jobs;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    bool ok = true;
    formats::IndexedScan sc;
    sc.state = IntCell(c, t, i, 0, where, &ok);
    const bool state_ok = ok;
    sc.pitch_deg = Cell(c, t, i, 1, where, &ok);
    sc.yaw_deg = Cell(c, t, i, 2, where, &ok);
    sc.stamp_start = Cell(c, t, i, 3, where, &ok);
    sc.stamp_end = Cell(c, t, i, 4, where, &ok);
    if (state_ok && !states->insert(sc.state).second) {
      c.rep->Add(where, t.lines[i], "duplicate state " + std::to_string(sc.state));
    }
    if (ok && sc.stamp_end <= sc.stamp_start) {
      c.rep->Add(where, t.lines[i], "stamp_end must be after stamp_start");
      ok = false;
    }
    if (ok && (std::abs(sc.pitch_deg) > 180 || std::abs(sc.yaw_deg) > 360)) {
      c.rep->Add(where, t.lines[i], "gimbal angles out of range (degrees expected)");
    }
    sc.path = SafePath(c, "stations/" + sid + "/scans", t.rows[i][5], where, t.lines[i]);
    if (!ok || sc.path.empty()) continue;
    st->scans.push_back(sc);
    jobs.push_back(
        {sc.path, t.lines[i], sc.stamp_end - sc.stamp_start, sc.stamp_start, {}, {}, {}});
  }
  Progress progress(log, "station " + sid + " scans", jobs.size());
#pragma omp parallel for schedule(dynamic)
  for (long i = 0; i < long(jobs.size()); ++i) {
    Job& j = jobs[i];
    // Per-point time is optional in a station scan: it matters for moving frames only.
    j.stats = CheckPcd(c, j.abs, -c.opt->point_time_slack_s, j.span + c.opt->point_time_slack_s,
                       &j.problems, j.stamp, false, &j.mapped);
  }
  progress.Tick(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    st->scans[i].points = (long long)jobs[i].stats.points;
    const std::string rel = fs::relative(jobs[i].abs, c.root).string();
    for (const auto& p : jobs[i].problems) c.rep->Add(rel, 0, p);
    if (!jobs[i].mapped.empty()) r->mapped.push_back({jobs[i].abs, jobs[i].stamp, jobs[i].mapped});
  }
}

void ReadStationImages(const Ctx& c, const std::string& sid, const formats::SessionMeta& meta,
                       const std::set<int>& states, formats::IndexedStation* st) {
  const std::string where = "stations/" + sid + "/images.csv";
  formats::CsvTable t;
  if (!LoadCsv(c, where, false, &t)) return;
  if (!CheckHeader(c, t, where, {"state", "file", "exposure_us"})) return;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    bool ok = true;
    formats::IndexedStationImage im;
    im.state = IntCell(c, t, i, 0, where, &ok);
    im.exposure_us = Cell(c, t, i, 2, where, &ok);
    if (ok && !states.count(im.state)) {
      c.rep->Add(where, t.lines[i], "state " + std::to_string(im.state) + " is not in scans.csv");
    }
    if (ok && im.exposure_us <= 0) c.rep->Add(where, t.lines[i], "exposure_us must be > 0");
    im.path = SafePath(c, "stations/" + sid + "/images", t.rows[i][1], where, t.lines[i]);
    if (!ok || im.path.empty()) continue;
    CheckImage(c, im.path, meta.camera.image, where, t.lines[i]);
    st->images.push_back(im);
  }
}

}  // namespace

void ReadStations(const Ctx& c, SessionReadResult* r, spdlog::logger* log) {
  const fs::path dir = c.root / "stations";
  r->summary["stations"]["count"] = 0;
  if (!fs::is_directory(dir)) return;
  std::vector<std::string> ids;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) ids.push_back(e.path().filename().string());
  }
  std::sort(ids.begin(), ids.end());
  long long points = 0;
  std::map<std::string, std::set<int>> listed;
  for (const std::string& sid : ids) {
    formats::IndexedStation st;
    st.id = sid;
    ReadStationPose(c, sid, &st);
    std::set<int> states;  // every state listed in scans.csv, valid or not
    ReadScans(c, sid, &st, &states, log, r);
    ReadStationImages(c, sid, r->meta, states, &st);
    listed[sid] = states;
    for (const auto& sc : st.scans) points += sc.points;
    r->index.stations.push_back(st);
  }
  r->summary["stations"]["count"] = ids.size();
  r->summary["stations"]["scan_points_total"] = points;
  const auto& cal = r->meta.calibration;
  if (cal.present) {
    bool found = false;
    for (const auto& [sid, states] : listed)
      found = found || (sid == cal.station && states.count(cal.state));
    if (!found) {
      c.rep->Add("session.yaml", 0,
                 "calibration: station '" + cal.station + "' state " + std::to_string(cal.state) +
                     " is not in the session");
    }
  }
}

namespace {

// Points in a TLS scan file: E57 and LAS from their headers (E57's XML and section headers,
// every page read CRC-checked), the others read whole. Throws FormatError naming the file.
uint64_t TlsPointCount(const std::string& path, const std::string& format) {
  if (format == "e57") {
    uint64_t n = 0;
    for (const auto& s : formats::ReadE57Info(path).scans) n += s.record_count;
    return n;
  }
  if (format == "las") return formats::ReadLasHeader(path).point_count;
  if (format == "ply") return formats::ReadPly(path).cloud.size();
  if (format == "pcd") return formats::ReadPcd(path).size();
  return formats::ReadPtx(path).cloud.size();
}

}  // namespace

void ReadTls(const Ctx& c, SessionReadResult* r) {
  const std::string where = "tls/tls.yaml";
  const fs::path p = c.root / where;
  if (!fs::exists(p)) return;
  c.files->push_back(p.string());
  r->index.tls.present = true;
  r->index.tls.yaml_path = p.string();
  try {
    YAML::Node n = formats::LoadYamlFile(p.string());
    const YAML::Node scans = n["scans"];
    if (!scans.IsSequence() || scans.size() == 0) {
      throw formats::FormatError(where, formats::YamlLine(n),
                                 "scans: need a list of {file, format}");
    }
    static const std::set<std::string> kFormats = {"ptx", "e57", "ply", "las", "laz", "pcd"};
    uint64_t points = 0;
    for (size_t i = 0; i < scans.size(); ++i) {
      const std::string key = "scans[" + std::to_string(i) + "]";
      const std::string file = formats::YamlString(scans[i]["file"], where, key + ".file");
      const std::string fmt = formats::YamlString(scans[i]["format"], where, key + ".format");
      if (!kFormats.count(fmt)) {
        c.rep->Add(where, formats::YamlLine(scans[i]),
                   key + ".format: unknown format '" + fmt + "'");
        continue;
      }
      std::string abs = SafePath(c, "tls", file, where, formats::YamlLine(scans[i]));
      if (abs.empty()) continue;
      // Opened now, so that a broken reference fails here with its name, not in register.
      try {
        points += TlsPointCount(abs, fmt);
      } catch (const formats::FormatError& e) {
        c.rep->Add("tls/" + file, e.line(), e.message());
        continue;
      }
      r->index.tls.scan_paths.push_back(abs);
      r->index.tls.scan_formats.push_back(fmt);
    }
    r->summary["tls"]["points"] = points;
    if (n["initial_guess"].IsDefined()) {
      formats::YamlRigid(n["initial_guess"]["tls_from_map"], where, "initial_guess.tls_from_map");
    }
  } catch (const formats::FormatError& e) {
    c.rep->Add(where, e.line(), e.message());
  } catch (const YAML::Exception& e) {  // e.g. a scalar where a map is expected
    c.rep->Add(where, e.mark.line >= 0 ? e.mark.line + 1 : 0, "malformed YAML: " + e.msg);
  }
  r->summary["tls"]["scans"] = r->index.tls.scan_paths.size();
}

}  // namespace hm::ingest
