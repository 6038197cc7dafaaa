// Internal helpers of the session reader (not used outside stages/ingest/).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "formats/csv.h"
#include "formats/session.h"
#include "stages/ingest/checks.h"
#include "stages/ingest/ingest.h"

namespace hm::ingest::internal {

// Adds problems with a per-file cap, so a million bad rows give a readable report.
class Reporter {
 public:
  Reporter(formats::Diagnostics* d, int cap) : d_(d), cap_(cap) {}
  void Add(const std::string& file, int line, const std::string& msg) {
    int& n = count_[file];
    ++n;
    if (n <= cap_) d_->Add(file, line, msg);
    if (n == cap_ + 1) d_->Add(file, 0, "more problems in this file not listed");
  }

 private:
  formats::Diagnostics* d_;
  int cap_;
  std::map<std::string, int> count_;
};

struct Ctx {
  std::filesystem::path root;  // canonical root
  Reporter* rep;
  const IngestOptions* opt;
  std::vector<std::string>* files;
};

// Resolves `rel` (a CSV cell or YAML value) under root/dir. Rejects absolute paths, '..',
// missing files and symlinks that lead outside the session. Returns "" on failure (reported).
std::string SafePath(const Ctx& c, const std::string& dir, const std::string& rel,
                     const std::string& where, int line);
// True when the CSV has exactly these columns in this order; else reports the header.
bool CheckHeader(const Ctx& c, const formats::CsvTable& t, const std::string& where,
                 const std::vector<std::string>& want);
// Loads root/rel; a missing file is a problem only when required.
bool LoadCsv(const Ctx& c, const std::string& rel, bool required, formats::CsvTable* t);
// Finite number / integer in a cell; reports and clears *ok otherwise (an integer cell holding
// "3.7", "1e20" or a value outside the type's range is refused, never truncated).
double Cell(const Ctx& c, const formats::CsvTable& t, size_t row, int col, const std::string& where,
            bool* ok);
int IntCell(const Ctx& c, const formats::CsvTable& t, size_t row, int col, const std::string& where,
            bool* ok);
long long Int64Cell(const Ctx& c, const formats::CsvTable& t, size_t row, int col,
                    const std::string& where, bool* ok);
// Reports row problems; rows maps the checked vector's index to the table row.
void ReportRowProblems(const Ctx& c, const formats::CsvTable& t, const std::string& where,
                       const std::vector<size_t>& rows, const std::vector<RowProblem>& probs);
// Reads an image's header once and checks it is 8-bit and of the rig's size (skipped when
// ingest.check_images is false).
void CheckImage(const Ctx& c, const std::string& abs, const formats::ImageGeometry& g,
                const std::string& where, int line);
// Parses and checks one cloud (per-point t must lie in [t_min, t_max]). Fields written by other
// tools are mapped first (formats/cloud_fields.h; absolute times relative to stamp_s); *mapped
// says what was mapped ("" = nothing). Station scans pass require_time = false.
CloudStats CheckPcd(const Ctx& c, const std::string& abs, double t_min, double t_max,
                    std::vector<std::string>* problems, double stamp_s, bool require_time,
                    std::string* mapped);

}  // namespace hm::ingest::internal
