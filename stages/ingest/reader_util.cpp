// Helpers of the session reader: path safety, CSV headers and cells, per-file problem caps.
#include "stages/ingest/reader_util.h"

#include <cmath>
#include <limits>

#include "formats/atomic_file.h"
#include "formats/cloud_fields.h"
#include "formats/csv.h"
#include "formats/error.h"
#include "formats/image_header.h"
#include "formats/pcd.h"

namespace hm::ingest::internal {
namespace fs = std::filesystem;

// Resolves `rel` (from a CSV cell or YAML) under root/dir. Rejects absolute paths, '..',
// missing files and symlinks that lead outside the session. Returns "" on failure.
std::string SafePath(const Ctx& c, const std::string& dir, const std::string& rel,
                     const std::string& where, int line) {
  if (rel.empty()) {
    c.rep->Add(where, line, "empty file name");
    return "";
  }
  if (rel.find('\0') != std::string::npos) {
    // The OS would read the name only up to the NUL: a different file than the cell says.
    c.rep->Add(where, line,
               "file name contains a NUL byte (at byte " + std::to_string(rel.find('\0')) + ")");
    return "";
  }
  fs::path p(rel);
  if (p.is_absolute()) {
    c.rep->Add(where, line, "absolute path '" + rel + "' not allowed (paths are relative)");
    return "";
  }
  for (const auto& part : p) {
    if (part == "..") {
      c.rep->Add(where, line, "path '" + rel + "' leaves the session folder ('..')");
      return "";
    }
  }
  fs::path full = c.root / dir / p;
  std::error_code ec;
  if (!fs::exists(full, ec)) {
    c.rep->Add(where, line, "missing file '" + (fs::path(dir) / p).string() + "'");
    return "";
  }
  fs::path canon = fs::canonical(full, ec);
  std::string rs = c.root.string() + "/";
  if (ec || canon.string().compare(0, rs.size(), rs) != 0) {
    c.rep->Add(where, line, "path '" + rel + "' resolves outside the session folder (symlink?)");
    return "";
  }
  if (!fs::is_regular_file(canon, ec)) {
    c.rep->Add(where, line, "'" + rel + "' is not a regular file");
    return "";
  }
  c.files->push_back(full.string());
  return full.string();
}

// Checks that a CSV has exactly the given columns in this order.
bool CheckHeader(const Ctx& c, const formats::CsvTable& t, const std::string& where,
                 const std::vector<std::string>& want) {
  if (t.header == want) return true;
  std::string w, got;
  for (const auto& s : want) w += (w.empty() ? "" : ",") + s;
  for (const auto& s : t.header) got += (got.empty() ? "" : ",") + s;
  c.rep->Add(where, 1, "bad header '" + got + "', expected '" + w + "'");
  return false;
}

bool LoadCsv(const Ctx& c, const std::string& rel, bool required, formats::CsvTable* t) {
  fs::path p = c.root / rel;
  if (!fs::exists(p)) {
    if (required) c.rep->Add(rel, 0, "missing file");
    return false;
  }
  c.files->push_back(p.string());
  try {
    *t = formats::ParseCsv(formats::ReadFile(p.string()), rel);
    return true;
  } catch (const formats::FormatError& e) {
    c.rep->Add(rel, e.line(), e.message());
    return false;
  }
}

double Cell(const Ctx& c, const formats::CsvTable& t, size_t row, int col, const std::string& where,
            bool* ok) {
  double v = 0;
  if (!formats::ParseDouble(t.rows[row][col], &v)) {
    c.rep->Add(where, t.lines[row], t.header[col] + ": not a number '" + t.rows[row][col] + "'");
    *ok = false;
  } else if (!std::isfinite(v)) {
    c.rep->Add(where, t.lines[row], t.header[col] + ": NaN or infinite value");
    *ok = false;
  }
  return v;
}

long long Int64Cell(const Ctx& c, const formats::CsvTable& t, size_t row, int col,
                    const std::string& where, bool* ok) {
  long long v = 0;
  const std::string& cell = t.rows[row][col];
  if (!formats::ParseInt64(cell, &v)) {
    // "3.7" or "1e20" parse as numbers but are no integers: refused, never truncated.
    double d = 0;
    const bool number = formats::ParseDouble(cell, &d);
    c.rep->Add(where, t.lines[row],
               t.header[col] + ": not an integer '" + cell + "'" +
                   (number ? " (a whole number within 64 bits is expected)" : ""));
    *ok = false;
    return 0;
  }
  return v;
}

int IntCell(const Ctx& c, const formats::CsvTable& t, size_t row, int col, const std::string& where,
            bool* ok) {
  bool parsed = true;
  const long long v = Int64Cell(c, t, row, col, where, &parsed);
  if (!parsed) {
    *ok = false;
    return 0;
  }
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    c.rep->Add(where, t.lines[row],
               t.header[col] + ": integer '" + t.rows[row][col] + "' out of range (at most " +
                   std::to_string(std::numeric_limits<int>::max()) + " in magnitude)");
    *ok = false;
    return 0;
  }
  return int(v);
}

void ReportRowProblems(const Ctx& c, const formats::CsvTable& t, const std::string& where,
                       const std::vector<size_t>& rows, const std::vector<RowProblem>& probs) {
  for (const auto& p : probs) c.rep->Add(where, t.lines[rows[p.row]], p.message);
}

// Parses and checks one cloud; returns its stats (points = 0 on failure).
CloudStats CheckPcd(const Ctx& c, const std::string& abs, double t_min, double t_max,
                    std::vector<std::string>* problems, double stamp_s, bool require_time,
                    std::string* mapped) {
  CloudStats st;
  try {
    formats::PointCloud cloud = formats::ReadPcd(abs);
    *mapped = formats::MapForeignFields(&cloud, stamp_s);
    *problems =
        CheckCloud(cloud, size_t(c.opt->min_points_per_cloud), t_max, t_min, &st, require_time);
  } catch (const formats::FormatError& e) {
    problems->push_back(e.message());
  }
  return st;
}

void CheckImage(const Ctx& c, const std::string& abs, const formats::ImageGeometry& g,
                const std::string& where, int line) {
  if (!c.opt->check_images) return;
  const std::string rel = fs::relative(abs, c.root).string();
  try {
    const formats::ImageInfo info = formats::ReadImageInfo(abs);
    // 16-bit PNG brackets are for calibrate's fusion (the other stages read images as 8-bit).
    if (info.bit_depth != 8 && !(info.kind == "png" && info.bit_depth == 16)) {
      c.rep->Add(where, line, "image '" + rel + "' is neither 8-bit nor 16-bit PNG");
    }
    if (info.rows != g.rows || info.cols != g.cols) {
      c.rep->Add(where, line,
                 "image '" + rel + "' is " + std::to_string(info.rows) + "x" +
                     std::to_string(info.cols) + ", rig.camera.image says " +
                     std::to_string(g.rows) + "x" + std::to_string(g.cols));
    }
  } catch (const formats::FormatError& e) {
    c.rep->Add(where, line, e.message() + " ('" + rel + "')");
  }
}

}  // namespace hm::ingest::internal
