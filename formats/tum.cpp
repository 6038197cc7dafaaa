#include "formats/tum.h"

#include <cmath>
#include <sstream>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/error.h"

namespace hm::formats {

std::vector<StampedPose> ParseTum(const std::string& text, const std::string& path) {
  std::vector<StampedPose> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    std::istringstream ls(line);
    std::string tok;
    double v[8];
    int n = 0;
    while (ls >> tok) {
      if (n == 8) throw FormatError(path, line_no, "more than 8 values");
      if (!ParseDouble(tok, &v[n]) || !std::isfinite(v[n])) {
        throw FormatError(path, line_no, "bad number '" + tok + "'");
      }
      ++n;
    }
    if (n != 8) throw FormatError(path, line_no, "expected 'stamp x y z qx qy qz qw'");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw FormatError(path, line_no, "quaternion is not unit length");
    }
    if (!out.empty() && v[0] <= out.back().stamp) {
      throw FormatError(path, line_no, "stamps must strictly increase");
    }
    StampedPose p;
    p.stamp = v[0];
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  return out;
}

std::vector<StampedPose> ReadTum(const std::string& path) { return ParseTum(ReadFile(path), path); }

void WriteTum(const std::string& path, const std::vector<StampedPose>& poses) {
  std::string s = "# stamp x y z qx qy qz qw  (map_from_base; s, m)\n";
  for (const auto& p : poses) {
    Eigen::Quaterniond q(p.pose.linear());
    const Eigen::Vector3d& t = p.pose.translation();
    s += FormatFixed(p.stamp, 9);
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) s += " " + FormatDouble(v);
    s += '\n';
  }
  WriteFileAtomic(path, s);
}

}  // namespace hm::formats
