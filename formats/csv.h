// CSV with a header row (RFC 4180 subset: comma separated, no quoted commas), as used by the
// session folder (frames.csv, imu.csv, images.csv, scans.csv) and by stage diagnostics.
#pragma once

#include <string>
#include <vector>

namespace hm::formats {

struct CsvTable {
  std::string path;                            // file it was read from (for messages)
  std::vector<std::string> header;             // column names, trimmed
  std::vector<std::vector<std::string>> rows;  // cells, trimmed; each row has header.size()
  std::vector<int> lines;                      // 1-based source line of each row

  // Index of a column, or -1.
  int Column(const std::string& name) const;
};

// Reads a CSV file. Throws FormatError (file:line) for a missing/empty file, an empty header,
// or a row whose cell count differs from the header. Blank lines are skipped; a trailing '\r'
// is dropped.
CsvTable ReadCsv(const std::string& path);
// Same, from text (path is used in messages only).
CsvTable ParseCsv(const std::string& text, const std::string& path);

// Strict number parsing: the whole cell must be a number; "nan"/"inf" parse but are reported
// by the caller through std::isfinite.
bool ParseDouble(const std::string& s, double* out);
bool ParseInt64(const std::string& s, long long* out);

// Shortest text that reads back to the same double ("%.17g" trimmed).
std::string FormatDouble(double v);
// Fixed number of decimals (e.g. 9 for stamps in seconds = ns resolution).
std::string FormatFixed(double v, int decimals);

// Writes header + rows atomically.
void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows);

}  // namespace hm::formats
