#include "stages/import/lidar_points.h"

#include <cmath>

namespace hm::importer {
namespace {

using formats::RosDecodeError;
using formats::RosPointField;

const RosPointField* FindField(const formats::PointCloud2Msg& m, const std::string& name) {
  for (const auto& f : m.fields) {
    if (f.name == name) {
      if (f.count != 1) {
        throw RosDecodeError("PointCloud2 field '" + name + "' has count " +
                             std::to_string(f.count) + " (1 expected)");
      }
      return &f;
    }
  }
  return nullptr;
}

bool IsFloat(uint8_t datatype) { return datatype == 7 || datatype == 8; }

}  // namespace

LidarFrame FrameFromCustomMsg(const formats::LivoxCustomMsg& m) {
  LidarFrame f;
  f.stamp_ns = m.header.stamp.Ns();
  const size_t n = m.points.size();
  f.xyz.resize(n);
  f.intensity.resize(n);
  f.t_ns.resize(n);
  f.tag.resize(n);
  const int64_t base = int64_t(m.timebase) - f.stamp_ns;
  for (size_t i = 0; i < n; ++i) {
    const auto& p = m.points[i];
    f.xyz[i] = Eigen::Vector3f(p.x, p.y, p.z);
    f.intensity[i] = p.reflectivity;
    f.t_ns[i] = base + int64_t(p.offset_time);
    f.tag[i] = p.tag;
  }
  return f;
}

LidarFrame FrameFromPointCloud2(const formats::PointCloud2Msg& m, std::string* time_rule) {
  LidarFrame f;
  f.stamp_ns = m.header.stamp.Ns();
  const RosPointField* fx = FindField(m, "x");
  const RosPointField* fy = FindField(m, "y");
  const RosPointField* fz = FindField(m, "z");
  if (!fx || !fy || !fz) throw RosDecodeError("PointCloud2 without fields x, y, z");
  const RosPointField* fi = FindField(m, "intensity");
  if (!fi) fi = FindField(m, "reflectivity");
  if (!fi) throw RosDecodeError("PointCloud2 without an intensity or reflectivity field");
  // Each name has one meaning (docs/import.md); the first present wins, in this order.
  const RosPointField* ft = nullptr;
  double scale_ns = 1;  // value × scale_ns = ns
  bool absolute = false;
  time_rule->clear();
  for (const char* name : {"offset_time", "timestamp", "t", "time", "curvature"}) {
    ft = FindField(m, name);
    if (!ft) continue;
    const std::string s = name;
    if (s == "offset_time") {
      *time_rule = "offset_time [ns since stamp]";
    } else if (s == "timestamp") {
      absolute = true;
      *time_rule = "timestamp [ns, absolute]";
    } else if (s == "t") {
      scale_ns = IsFloat(ft->datatype) ? 1e9 : 1;
      *time_rule = IsFloat(ft->datatype) ? "t [s since stamp]" : "t [ns since stamp]";
    } else if (s == "time") {
      scale_ns = 1e9;
      *time_rule = "time [s since stamp]";
    } else {
      scale_ns = 1e6;
      *time_rule = "curvature [ms since stamp, FAST-LIO]";
    }
    break;
  }
  const RosPointField* ftag = FindField(m, "tag");
  const size_t n = size_t(m.width) * m.height;
  f.xyz.reserve(n);
  f.intensity.reserve(n);
  if (ft) f.t_ns.reserve(n);
  if (ftag) f.tag.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double x = formats::PointCloud2Value(m, *fx, i);
    const double y = formats::PointCloud2Value(m, *fy, i);
    const double z = formats::PointCloud2Value(m, *fz, i);
    // Organized clouds mark missing returns with NaN; they are not points.
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    f.xyz.emplace_back(float(x), float(y), float(z));
    f.intensity.push_back(float(formats::PointCloud2Value(m, *fi, i)));
    if (ft) {
      const double v = formats::PointCloud2Value(m, *ft, i);
      f.t_ns.push_back(absolute ? int64_t(std::llround(v)) - f.stamp_ns
                                : int64_t(std::llround(v * scale_ns)));
    }
    if (ftag) f.tag.push_back(uint8_t(formats::PointCloud2Value(m, *ftag, i)));
  }
  return f;
}

int NoiseLevelFromName(const std::string& name) {
  if (name == "high") return 1;
  if (name == "moderate") return 2;
  if (name == "low") return 3;
  return 0;
}

bool IsLivoxNoise(uint8_t tag, int level) {
  if (level <= 0) return false;
  const int spatial = tag & 0x3, intensity = (tag >> 2) & 0x3;
  return (spatial != 0 && spatial <= level) ||
         (intensity != 0 && intensity != 3 && intensity <= level);
}

size_t DropNoise(LidarFrame* f, int level) {
  if (level <= 0 || f->tag.empty()) return 0;
  size_t k = 0;
  const bool has_t = !f->t_ns.empty();
  for (size_t i = 0; i < f->xyz.size(); ++i) {
    if (IsLivoxNoise(f->tag[i], level)) continue;
    f->xyz[k] = f->xyz[i];
    f->intensity[k] = f->intensity[i];
    if (has_t) f->t_ns[k] = f->t_ns[i];
    f->tag[k] = f->tag[i];
    ++k;
  }
  const size_t dropped = f->xyz.size() - k;
  f->xyz.resize(k);
  f->intensity.resize(k);
  if (has_t) f->t_ns.resize(k);
  f->tag.resize(k);
  return dropped;
}

}  // namespace hm::importer
