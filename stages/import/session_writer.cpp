#include "stages/import/session_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <fstream>

#include "formats/csv.h"
#include "formats/error.h"
#include "formats/png.h"
#include "formats/yaml_util.h"

namespace hm::importer {

formats::SessionMeta ReadRig(const std::string& path, double bag_start_s) {
  YAML::Node n = formats::LoadYamlFile(path);
  if (!n.IsMap()) throw formats::FormatError(path, 0, "top level must be a map");
  if (!n["rig"].IsDefined()) throw formats::FormatError(path, 0, "missing key 'rig'");
  // Ids the rig file leaves out come from the recording: its start time, in UTC.
  const std::time_t t = std::time_t(bag_start_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char id[32], iso[32];
  std::strftime(id, sizeof(id), "%Y-%m-%d_%H%M%S", &tm);
  std::strftime(iso, sizeof(iso), "%Y-%m-%dT%H:%M:%SZ", &tm);
  if (!n["format_version"].IsDefined()) n["format_version"] = 1;
  if (!n["session_id"].IsDefined()) n["session_id"] = std::string(id);
  if (!n["site"].IsDefined()) n["site"] = "";
  if (!n["recorded_at"].IsDefined()) n["recorded_at"] = std::string(iso);
  formats::Diagnostics diag;
  formats::SessionMeta meta = formats::SessionMetaFromYaml(n, path, &diag);
  if (!diag.ok()) {
    std::string all;
    for (const auto& p : diag.problems()) {
      all += (all.empty() ? "" : "; ") +
             (p.line > 0 ? "line " + std::to_string(p.line) + ": " : "") + p.message;
    }
    throw formats::FormatError(path, diag.problems().front().line,
                               std::to_string(diag.size()) + " problem(s) in the rig file: " + all);
  }
  return meta;
}

std::string CheckTopic(const formats::RosBag& bag, const std::string& topic,
                       const std::vector<std::string>& types, const std::string& option) {
  const formats::RosTopicInfo* t = bag.Find(topic);
  if (!t || t->messages == 0) {
    std::string have;
    for (const auto& x : bag.topics()) have += " " + x.topic + " (" + x.datatype + ")";
    throw formats::FormatError(
        bag.path(), 0,
        "topic " + topic + " (import." + option +
            "): empty topic, no messages; the bag has:" + (have.empty() ? " nothing" : have));
  }
  bool known = false;
  std::string list;
  for (const auto& ty : types) {
    known = known || ty == t->datatype;
    list += (list.empty() ? "" : ", ") + ty;
  }
  if (!known) {
    throw formats::FormatError(bag.path(), 0,
                               "topic " + topic + ": unsupported type " + t->datatype +
                                   " (import." + option + " takes " + list + ")");
  }
  const std::string want = formats::RosKnownMd5(t->datatype);
  if (bag.has_md5() && t->md5sum != want) {
    throw formats::FormatError(bag.path(), 0,
                               "topic " + topic + ": md5 mismatch for " + t->datatype +
                                   ": the bag says " + t->md5sum + ", the definition gives " +
                                   want + " (a different message layout under the same name)");
  }
  return t->datatype;
}

void WritePayload(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (!out) throw formats::FormatError(path, 0, "cannot write (disk full or no permission?)");
}

void SyncFolder(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  const bool ok = fd >= 0 && ::syncfs(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok) throw formats::FormatError(dir, 0, "cannot sync the written files to disk");
}

std::string MessageWhere(const formats::RosBagMessage& m) {
  return "topic " + *m.topic + " message " + std::to_string(m.index) + " (" + *m.datatype + ")";
}

void StampOrder::Next(const std::string& bag, const formats::RosBagMessage& m, int64_t stamp_ns) {
  if (have_ && stamp_ns <= last_ns_) {
    throw formats::FormatError(bag, 0,
                               MessageWhere(m) + ": stamps go backwards: header stamp " +
                                   formats::FormatFixed(double(stamp_ns) * 1e-9, 9) +
                                   " s is not after the previous message's " +
                                   formats::FormatFixed(double(last_ns_) * 1e-9, 9) + " s");
  }
  have_ = true;
  last_ns_ = stamp_ns;
}

formats::PointCloud EmptyCloud(bool with_time) {
  formats::PointCloud c;
  c.fields.push_back({"intensity", formats::ScalarType::kFloat32, {}});
  if (with_time) c.fields.push_back({"t", formats::ScalarType::kFloat32, {}});
  return c;
}

void AppendPoints(const LidarFrame& f, int64_t t0_ns, int64_t t_min_ns, int64_t t_max_ns,
                  formats::PointCloud* cloud) {
  const bool with_time = cloud->fields.size() > 1;
  auto& in = cloud->fields[0].values;
  // Geometric growth: a station scan gathers a few hundred frames.
  const size_t need = cloud->xyz.size() + f.xyz.size();
  if (cloud->xyz.capacity() < need) {
    const size_t cap = std::max(need, 2 * cloud->xyz.capacity());
    cloud->xyz.reserve(cap);
    for (auto& field : cloud->fields) field.values.reserve(cap);
  }
  for (size_t i = 0; i < f.xyz.size(); ++i) {
    const int64_t abs_ns = f.stamp_ns + (f.t_ns.empty() ? 0 : f.t_ns[i]);
    if (abs_ns < t_min_ns || abs_ns > t_max_ns) continue;
    cloud->xyz.push_back(f.xyz[i].cast<double>());
    in.push_back(f.intensity[i]);
    if (with_time) cloud->fields[1].values.push_back(double(abs_ns - t0_ns) * 1e-9);
  }
}

std::string ImageBytes(const std::string& datatype, const uint8_t* data, size_t size,
                       formats::RosWire wire, int64_t* stamp_ns, std::string* ext) {
  if (datatype == "sensor_msgs/CompressedImage") {
    formats::CompressedImageMsg m = formats::DecodeCompressedImage(data, size, wire);
    *stamp_ns = m.header.stamp.Ns();
    const auto& d = m.data;
    if (d.size() >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) {
      *ext = "jpg";
    } else if (d.size() >= 8 && d[0] == 0x89 && d[1] == 'P' && d[2] == 'N' && d[3] == 'G') {
      *ext = "png";
    } else {
      throw formats::RosDecodeError("format '" + m.format +
                                    "': the data is neither JPEG nor PNG (by its first bytes)");
    }
    return std::string(d.begin(), d.end());
  }
  formats::ImageMsg m = formats::DecodeImage(data, size, wire);
  *stamp_ns = m.header.stamp.Ns();
  int channels = 0;
  if (m.encoding == "rgb8" || m.encoding == "bgr8") channels = 3;
  if (m.encoding == "mono8") channels = 1;
  if (channels == 0) {
    throw formats::RosDecodeError("encoding '" + m.encoding +
                                  "' is not supported (rgb8, bgr8, mono8)");
  }
  if (m.step < m.width * uint32_t(channels)) {
    throw formats::RosDecodeError("step " + std::to_string(m.step) + " is shorter than width " +
                                  std::to_string(m.width) + " x " + std::to_string(channels));
  }
  std::vector<uint8_t> px(size_t(m.width) * m.height * channels);
  for (uint32_t r = 0; r < m.height; ++r) {
    const uint8_t* src = m.data.data() + size_t(r) * m.step;
    uint8_t* dst = px.data() + size_t(r) * m.width * channels;
    for (uint32_t c = 0; c < m.width * uint32_t(channels); ++c) dst[c] = src[c];
    if (m.encoding == "bgr8") {
      for (uint32_t c = 0; c < m.width; ++c) std::swap(dst[3 * c], dst[3 * c + 2]);
    }
  }
  *ext = "png";
  return formats::EncodePng(int(m.width), int(m.height), channels, px);
}

}  // namespace hm::importer
