#include "formats/ptx.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"

namespace hm::formats {
namespace {

constexpr int kMaxValuesPerLine = 8;  // a point line has 4 or 7; one more detects junk

// Reads lines and splits them into numbers, keeping the line number for messages.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw FormatError(path, 0, "cannot open PTX file");
  }
  int line() const { return line_; }
  // Next non-blank line; false at end of file.
  bool NextNonBlank() {
    while (std::getline(in_, text_)) {
      ++line_;
      if (!text_.empty() && text_.back() == '\r') text_.pop_back();
      if (text_.find_first_not_of(" \t") != std::string::npos) return true;
    }
    return false;
  }
  // Next line, which must exist; `what` names it for the message.
  void NextRequired(const std::string& what) {
    if (!NextNonBlank()) throw FormatError(path_, line_ + 1, "file ends before " + what);
  }
  // Parses the current line into values; returns their count (at most kMaxValuesPerLine).
  int Split(double* out) {
    const char* p = text_.data();
    const char* end = p + text_.size();
    int n = 0;
    while (true) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == ',')) ++p;
      if (p == end) return n;
      if (n == kMaxValuesPerLine) return n + 1;
      if (*p == '+') ++p;  // from_chars does not take a leading '+'
      auto [next, ec] = std::from_chars(p, end, out[n]);
      if (ec != std::errc() || (next < end && *next != ' ' && *next != '\t' && *next != ',')) {
        throw FormatError(path_, line_, "not a number: '" + text_ + "'");
      }
      ++n;
      p = next;
    }
  }
  // The current line as exactly `n` numbers.
  void Expect(int n, double* out, const std::string& what) {
    if (Split(out) != n) {
      throw FormatError(
          path_, line_,
          "expected " + std::to_string(n) + " numbers (" + what + "), got '" + text_ + "'");
    }
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string text_;
  int line_ = 0;
};

int ReadCount(LineReader* r, const std::string& what) {
  double v[kMaxValuesPerLine];
  r->Expect(1, v, what);
  if (!(v[0] >= 1 && v[0] <= std::numeric_limits<int>::max()) || v[0] != std::floor(v[0])) {
    throw FormatError(r->path(), r->line(), what + " must be a positive integer");
  }
  return static_cast<int>(v[0]);
}

PtxScanHeader ReadHeader(LineReader* r) {
  PtxScanHeader h;
  h.columns = ReadCount(r, "number of columns");
  r->NextRequired("the number of rows");
  h.rows = ReadCount(r, "number of rows");
  double v[kMaxValuesPerLine];
  r->NextRequired("the scanner position");
  r->Expect(3, v, "scanner position");
  h.scanner_position = Eigen::Vector3d(v[0], v[1], v[2]);
  for (int i = 0; i < 3; ++i) {
    r->NextRequired("the scanner axes");
    r->Expect(3, v, "scanner axis");
    h.scanner_axes.row(i) = Eigen::RowVector3d(v[0], v[1], v[2]);
  }
  Eigen::Matrix4d stored;
  for (int i = 0; i < 4; ++i) {
    r->NextRequired("the 4x4 transformation matrix");
    r->Expect(4, v, "transformation matrix row");
    stored.row(i) = Eigen::RowVector4d(v[0], v[1], v[2], v[3]);
  }
  // Stored for row vectors (translation in the last row): transpose to act on columns.
  h.common_from_scan = stored.transpose();
  if (!h.common_from_scan.allFinite() ||
      (h.common_from_scan.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw FormatError(r->path(), r->line(),
                      "transformation matrix is not affine (its fourth column must be 0 0 0 1)");
  }
  return h;
}

std::string Fixed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

}  // namespace

PtxData ReadPtx(const std::string& path) {
  LineReader r(path);
  PtxData d;
  PointCloud& c = d.cloud;
  c.position_type = ScalarType::kFloat64;
  std::vector<double> intensity, scan_index, red, green, blue;
  bool any_rgb = false;
  double v[kMaxValuesPerLine + 1];
  while (r.NextNonBlank()) {
    PtxScanInfo info;
    info.header_line = r.line();
    info.header = ReadHeader(&r);
    info.first_point = c.xyz.size();
    const uint64_t cells =
        static_cast<uint64_t>(info.header.columns) * static_cast<uint64_t>(info.header.rows);
    const Eigen::Matrix3d rot = info.header.common_from_scan.topLeftCorner<3, 3>();
    const Eigen::Vector3d trans = info.header.common_from_scan.topRightCorner<3, 1>();
    const int scan = static_cast<int>(d.scans.size());
    if (scan > std::numeric_limits<uint16_t>::max()) {
      throw FormatError(path, r.line(), "more than 65536 scans in one file");
    }
    int width = 0;  // values per point line, fixed by the scan's first line
    for (uint64_t k = 0; k < cells; ++k) {
      if (!r.NextNonBlank()) {
        throw FormatError(path, r.line() + 1,
                          "scan " + std::to_string(scan) + " (header at line " +
                              std::to_string(info.header_line) + ") ends after " +
                              std::to_string(k) + " of " + std::to_string(cells) + " points");
      }
      const int n = r.Split(v);
      if (n != 4 && n != 7) {
        throw FormatError(
            path, r.line(),
            "a point line has 4 (x y z i) or 7 (x y z i r g b) values, got " + std::to_string(n));
      }
      // Exporters differ on how wide a "no return" line is, so only returns fix the width.
      if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) {
        ++info.missing;
        continue;
      }
      if (width == 0) {
        width = n;
        info.has_rgb = n == 7;
        any_rgb |= info.has_rgb;
      } else if (n != width) {
        throw FormatError(path, r.line(),
                          "expected " + std::to_string(width) +
                              " values like the scan's first point, got " + std::to_string(n));
      }
      c.xyz.push_back(rot * Eigen::Vector3d(v[0], v[1], v[2]) + trans);
      intensity.push_back(v[3]);
      scan_index.push_back(scan);
      red.push_back(info.has_rgb ? v[4] : 0.0);
      green.push_back(info.has_rgb ? v[5] : 0.0);
      blue.push_back(info.has_rgb ? v[6] : 0.0);
      if (info.has_rgb) {
        for (int q = 4; q < 7; ++q) {
          if (!(v[q] >= 0 && v[q] <= 255)) {
            throw FormatError(path, r.line(), "colour value outside 0..255");
          }
        }
      }
    }
    info.point_count = c.xyz.size() - info.first_point;
    d.scans.push_back(info);
  }
  if (d.scans.empty()) throw FormatError(path, 0, "no scan in PTX file (empty)");
  c.fields.push_back({"intensity", ScalarType::kFloat32, std::move(intensity)});
  c.fields.push_back({"scan_index", ScalarType::kUInt16, std::move(scan_index)});
  if (any_rgb) {
    c.fields.push_back({"red", ScalarType::kUInt8, std::move(red)});
    c.fields.push_back({"green", ScalarType::kUInt8, std::move(green)});
    c.fields.push_back({"blue", ScalarType::kUInt8, std::move(blue)});
  }
  return d;
}

void WritePtx(const std::string& path, const std::vector<PtxScanGrid>& scans) {
  if (scans.empty()) throw FormatError(path, 0, "PTX: no scan to write");
  AtomicFile file(path);
  std::ofstream& out = file.stream();
  std::string block;
  for (size_t s = 0; s < scans.size(); ++s) {
    const PtxScanGrid& g = scans[s];
    const PtxScanHeader& h = g.header;
    const size_t cells = static_cast<size_t>(h.columns) * static_cast<size_t>(h.rows);
    const std::string which = "PTX scan " + std::to_string(s) + ": ";
    if (h.columns < 1 || h.rows < 1 || g.xyz.size() != cells || g.intensity.size() != cells ||
        (!g.rgb.empty() && g.rgb.size() != cells)) {
      throw FormatError(path, 0,
                        which + "xyz, intensity and rgb must have rows x columns = " +
                            std::to_string(cells) + " entries");
    }
    out << h.columns << '\n' << h.rows << '\n';
    auto row3 = [&out](const Eigen::RowVector3d& r) {
      out << FormatDouble(r[0]) << ' ' << FormatDouble(r[1]) << ' ' << FormatDouble(r[2]) << '\n';
    };
    row3(h.scanner_position.transpose());
    for (int i = 0; i < 3; ++i) row3(h.scanner_axes.row(i));
    const Eigen::Matrix4d stored = h.common_from_scan.transpose();
    for (int i = 0; i < 4; ++i) {
      out << FormatDouble(stored(i, 0)) << ' ' << FormatDouble(stored(i, 1)) << ' '
          << FormatDouble(stored(i, 2)) << ' ' << FormatDouble(stored(i, 3)) << '\n';
    }
    for (size_t k = 0; k < cells; ++k) {
      block.clear();
      const Eigen::Vector3d& p = g.xyz[k];
      if (!p.allFinite()) {
        block = g.rgb.empty() ? "0 0 0 0\n" : "0 0 0 0 0 0 0\n";
      } else {
        // Within half the written resolution of the origin it would read back as "no return".
        if (p.cwiseAbs().maxCoeff() < 5e-7) {
          throw FormatError(path, 0,
                            which + "point " + std::to_string(k) +
                                " is at the scanner origin, which PTX reserves for "
                                "'no return'");
        }
        block =
            Fixed(p.x()) + ' ' + Fixed(p.y()) + ' ' + Fixed(p.z()) + ' ' + Fixed(g.intensity[k]);
        if (!g.rgb.empty()) {
          for (int q = 0; q < 3; ++q) block += ' ' + std::to_string(g.rgb[k][q]);
        }
        block += '\n';
      }
      out << block;
    }
  }
  file.Commit();
}

}  // namespace hm::formats
